// Scene files as hostile input: every number a file gives that meets a size is checked without
// wrapping, hierarchies of any depth and breadth stay bounded, deep JSON never reaches the
// parser, huge faces and thousands of materials load in linear time, and names with control
// characters are escaped.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "core/scene/scene.h"
#include "core/scene/scene_test_util.h"

namespace envlight {
namespace {

using test::inputErrorOf;
using test::TempDir;

std::string floats(std::initializer_list<float> v) {
    std::string s;
    for (float f : v) s.append(reinterpret_cast<const char*>(&f), 4);
    return s;
}

// A glTF of one triangle, positions in side.bin (36 bytes), with `accessor`, `view` and `nodes`
// spliced in as JSON.
std::string gltfWith(const std::string& accessor, const std::string& view,
                     const std::string& nodes = R"([{"mesh":0}])", const std::string& sceneNodes = "[0]") {
    return R"({"asset":{"version":"2.0"},"scenes":[{"nodes":)" + sceneNodes + R"(}],"nodes":)" + nodes +
           R"(,"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"accessors":[)" + accessor +
           R"(],"bufferViews":[)" + view + R"(],"buffers":[{"byteLength":36,"uri":"side.bin"}]})";
}
const char* kAccessor = R"({"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"})";
const char* kView = R"({"buffer":0,"byteLength":36})";

std::string glb(std::string json, const std::string& bin = "") {
    json.append((4 - json.size() % 4) % 4, ' ');
    auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
    std::string chunks = u32(uint32_t(json.size())) + "JSON" + json;
    if (!bin.empty()) chunks += u32(uint32_t(bin.size())) + std::string("BIN\0", 4) + bin;
    return "glTF" + u32(2) + u32(uint32_t(12 + chunks.size())) + chunks;
}

TEST(SceneHostile, accessorAndBufferViewRangesThatWrapAround64BitsAreRefused) {
    TempDir dir;
    dir.write("side.bin", floats({0, 0, 0, 1, 0, 0, 0, 1, 0}));
    ASSERT_EQ(loadScene(dir.write("ok.gltf", gltfWith(kAccessor, kView))).triangleCount(), 1u);
    const std::vector<std::pair<std::string, std::string>> cases = {
        // byteOffset near 2^64: start + (count-1) * stride + 12 wraps to a small number.
        {R"({"bufferView":0,"byteOffset":18446744073709551600,"componentType":5126,"count":3,"type":"VEC3"})", kView},
        // (count - 1) * stride wraps.
        {R"({"bufferView":0,"componentType":5126,"count":1537228672809129302,"type":"VEC3"})", kView},
        {kAccessor, R"({"buffer":0,"byteLength":36,"byteStride":6148914691236517206})"},
        // the view's offset + length wraps.
        {kAccessor, R"({"buffer":0,"byteOffset":18446744073709551608,"byteLength":36})"},
        {kAccessor, R"({"buffer":0,"byteLength":40})"},
        {R"({"bufferView":0,"byteOffset":4,"componentType":5126,"count":3,"type":"VEC3"})", kView},
    };
    for (size_t i = 0; i < cases.size(); ++i) {
        const std::string p = dir.write("wrap" + std::to_string(i) + ".gltf", gltfWith(cases[i].first, cases[i].second));
        const std::string msg = inputErrorOf([&] { loadScene(p); });
        EXPECT_EQ(msg.rfind(p + ": ", 0), 0u) << i << ": " << msg;
    }
}

TEST(SceneHostile, indicesBeyondTheVertexCountAreRefused) {
    TempDir dir;
    std::string bin = floats({0, 0, 0, 1, 0, 0, 0, 1, 0});
    const uint16_t idx[4] = {0, 1, 3, 0};
    bin.append(reinterpret_cast<const char*>(idx), sizeof idx);
    dir.write("side.bin", bin);
    std::string g = gltfWith(std::string(kAccessor) + R"(,{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"})",
                             std::string(kView) + R"(,{"buffer":0,"byteOffset":36,"byteLength":8})");
    g.replace(g.find(R"("POSITION":0})"), 13, R"("POSITION":0},"indices":1)");
    g.replace(g.find(R"("byteLength":36,"uri")"), 15, R"("byteLength":44)");
    EXPECT_NE(inputErrorOf([&] { loadScene(dir.write("idx.gltf", g)); }).find("index 3 out of range (3 vertices)"), std::string::npos);
    for (const char* face : {"f 1 2 4\n", "f 1 2 -4\n", "f 1 2 2147483648\n", "f 1 2 0\n"}) {
        const std::string p = dir.write("idx.obj", std::string("v 0 0 0\nv 1 0 0\nv 0 1 0\n") + face);
        const std::string msg = inputErrorOf([&] { loadScene(p); });
        EXPECT_EQ(msg.rfind(p + ": ", 0), 0u) << face << msg;
    }
}

TEST(SceneHostile, aFortyThousandDeepNodeChainLoadsWithoutRecursion) {
    TempDir dir;
    dir.write("side.bin", floats({0, 0, 0, 1, 0, 0, 0, 1, 0}));
    const int depth = 40000;
    std::string nodes = "[";
    for (int i = 0; i < depth; ++i)
        nodes += i + 1 < depth ? R"({"translation":[0.001,0,0],"children":[)" + std::to_string(i + 1) + "]}," : R"({"mesh":0}])";
    const Scene s = loadScene(dir.write("chain.gltf", gltfWith(kAccessor, kView, nodes)));
    ASSERT_EQ(s.triangleCount(), 1u);
    EXPECT_NEAR(s.meshes[0].positions[1].x, 1.0f + 0.001f * (depth - 1), 1e-3f);
}

TEST(SceneHostile, aNodeDagWithTwoToTheFortyPathsIsRefusedAtTheVisitLimit) {
    TempDir dir;
    dir.write("side.bin", floats({0, 0, 0, 1, 0, 0, 0, 1, 0}));
    std::string nodes = "[";
    for (int i = 0; i < 40; ++i)
        nodes += R"({"children":[)" + std::to_string(i + 1) + "," + std::to_string(i + 1) + "]},";
    nodes += "{}]";
    const std::string p = dir.write("dag.gltf", gltfWith(kAccessor, kView, nodes));
    const std::string msg = inputErrorOf([&] { loadScene(p); });
    EXPECT_NE(msg.find("more than 1000000 glTF node visits"), std::string::npos) << msg;
    // With a mesh on every node, the mesh instances run out first.
    std::string meshes = nodes;
    for (size_t at = 0; (at = meshes.find(R"({"children")", at)) != std::string::npos; at += 10)
        meshes.replace(at, 1, R"({"mesh":0,)");
    const std::string m = dir.write("dag_meshes.gltf", gltfWith(kAccessor, kView, meshes));
    EXPECT_NE(inputErrorOf([&] { loadScene(m); }).find("more than 100000 meshes"), std::string::npos);
    // Cycles are refused.
    const std::string cyc = dir.write("cycle.gltf", gltfWith(kAccessor, kView, R"([{"mesh":0,"children":[1]},{"children":[0]}])"));
    EXPECT_NE(inputErrorOf([&] { loadScene(cyc); }).find("cycle"), std::string::npos);
}

TEST(SceneHostile, deeplyNestedJsonIsRefusedBeforeTinygltfParsesIt) {
    TempDir dir;
    dir.write("side.bin", floats({0, 0, 0, 1, 0, 0, 0, 1, 0}));
    const std::string deep = std::string(20000, '[') + std::string(20000, ']');
    std::string g = gltfWith(kAccessor, kView, R"([{"mesh":0,"extras":)" + deep + "}]");
    for (const std::string& p : {dir.write("deep.gltf", g), dir.write("deep.glb", glb(g))}) {
        const std::string msg = inputErrorOf([&] { loadScene(p); });
        EXPECT_NE(msg.find("nests deeper than"), std::string::npos) << msg;
    }
    // Brackets inside strings do not count; 64 levels are fine.
    const std::string ok = gltfWith(kAccessor, kView, R"([{"mesh":0,"name":")" + std::string(1000, '[') + R"(","extras":)" +
                                                          std::string(60, '[') + std::string(60, ']') + "}]");
    EXPECT_EQ(loadScene(dir.write("ok.gltf", ok)).triangleCount(), 1u);
}

TEST(SceneHostile, aMillionCornerFaceIsTriangulatedInLinearTime) {
    TempDir dir;
    const int n = 1000000;
    std::string obj;
    obj.reserve(size_t(n) * 40);
    for (int i = 0; i < n; ++i) {
        const double a = 2 * 3.14159265358979 * i / n;
        obj += "v " + std::to_string(std::cos(a)) + " 0 " + std::to_string(std::sin(a)) + "\n";
    }
    obj += "f";
    for (int i = 1; i <= n; ++i) obj += " " + std::to_string(i);
    obj += "\n";
    const Scene s = loadScene(dir.write("disc.obj", obj));  // quadratic: hours; linear: seconds
    EXPECT_EQ(s.triangleCount(), size_t(n - 2));
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.meshes[0].positions.size(), size_t(n));
    // A fan from the first corner: every triangle has corner 0, then i and i + 1.
    const std::vector<uint32_t>& ix = s.meshes[0].indices;
    EXPECT_EQ(std::vector<uint32_t>(ix.end() - 3, ix.end()), (std::vector<uint32_t>{0, uint32_t(n - 2), uint32_t(n - 1)}));
    // A quad is split along its shorter diagonal.
    const Scene q = loadScene(dir.write("quad.obj", "v 0 0 0\nv 1 0 0\nv 3 1 0\nv 0 1 0\nf 1 2 3 4\n"));
    ASSERT_EQ(q.meshes.at(0).indices.size(), 6u);
    EXPECT_EQ(q.meshes[0].indices, (std::vector<uint32_t>{0, 1, 3, 1, 2, 3}));
}

// Ten thousand materials over a hundred thousand faces, each face switching material: the
// faces are bucketed by material in one pass (a walk over the faces per material would be a
// billion face visits, seconds here; the pass takes a fraction of one). The meshes come in
// material order (faces without one first), each with its faces in file order.
TEST(SceneHostile, tenThousandMaterialsOverAHundredThousandFacesLoadInOnePass) {
    TempDir dir;
    const int materials = 10000, faces = 100000;
    std::string mtl;
    for (int m = 0; m < materials; ++m) mtl += "newmtl m" + std::to_string(m) + "\nKd 0.5 0.5 0.5\n";
    dir.write("many.mtl", mtl);
    // Face i has its own three corners at x = i; face 0 has no material, face i > 0 has
    // material (i - 1) % materials.
    std::string obj = "mtllib many.mtl\n";
    obj.reserve(size_t(faces) * 80);
    for (int i = 0; i <= faces; ++i) {
        const std::string x = std::to_string(i);
        obj += "v " + x + " 0 0\nv " + x + " 1 0\nv " + x + " 0 1\n";
    }
    obj += "f 1 2 3\n";
    for (int i = 1; i <= faces; ++i) {
        const std::string c = std::to_string(3 * i + 1);
        obj += "usemtl m" + std::to_string((i - 1) % materials) + "\nf " + c + " " + std::to_string(3 * i + 2) + " " +
               std::to_string(3 * i + 3) + "\n";
    }
    const Scene s = loadScene(dir.write("many.obj", obj));
    EXPECT_EQ(s.materials.size(), size_t(materials + 1));
    EXPECT_EQ(s.triangleCount(), size_t(faces + 1));
    ASSERT_EQ(s.meshes.size(), size_t(materials + 1));
    EXPECT_EQ(s.meshes[0].material, 0u);
    EXPECT_EQ(s.meshes[0].positions.at(0).x, 0.0f);
    for (int m = 0; m < materials; ++m) {
        const Mesh& mesh = s.meshes[size_t(m) + 1];
        ASSERT_EQ(mesh.material, uint32_t(m + 1));
        ASSERT_EQ(mesh.triangleCount(), size_t(faces / materials));
        for (size_t t = 0; t < mesh.triangleCount(); ++t)  // face 1 + m + t * materials, its corners in order
            for (int k = 0; k < 3; ++k) {
                const glm::vec3 p = mesh.positions[mesh.indices[3 * t + size_t(k)]];
                ASSERT_EQ(p, glm::vec3(float(1 + m + int(t) * materials), float(k == 1), float(k == 2))) << m << " " << t;
            }
    }
}

// tinyobjloader's skin-weight lines (vw) convert joint ids from any real to int, undefined past
// int's range (the scene fuzzer's find; its seed obj_skin_weights keeps it, since Debian's
// library here is not instrumented); they are blanked before the library parses, and the rest
// of the file loads as without them.
TEST(SceneHostile, skinWeightLinesWithHugeJointIdsNeverReachTheParser) {
    TempDir dir;
    const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    const Scene plain = loadScene(dir.write("plain.obj", tri + "f 1 2 3\n"));
    const Scene s = loadScene(dir.write("vw.obj", tri + "vw 0 18446744073709551615 0.5 1e300 0.5\n  vw 1 -1e40 1\nf 1 2 3\n"));
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.meshes[0].positions, plain.meshes.at(0).positions);
    EXPECT_EQ(s.meshes[0].indices, plain.meshes[0].indices);
}

TEST(SceneHostile, objCountsPastTheLimitsAreRefusedBeforeParsing) {
    TempDir dir;
    SceneLoadOptions small;
    small.maxTriangles = 10;
    small.maxVertices = 10;
    std::string verts;
    for (int i = 0; i < 11; ++i) verts += "v 0 0 " + std::to_string(i) + "\n";
    EXPECT_NE(inputErrorOf([&] { loadScene(dir.write("v.obj", verts + "f 1 2 3\n"), small); }).find("11 vertex positions (v)"),
              std::string::npos);
    std::string face = "v 0 0 0\nf";
    for (int i = 0; i < 13; ++i) face += " 1";
    EXPECT_NE(inputErrorOf([&] { loadScene(dir.write("f.obj", face + "\n"), small); }).find("11 triangles"), std::string::npos);
    std::string groups = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    std::string mtl;
    for (uint64_t i = 0; i <= kMaxObjMaterials; ++i) mtl += "newmtl m\n";
    dir.write("many.mtl", mtl);
    EXPECT_NE(inputErrorOf([&] { loadScene(dir.write("m.obj", "mtllib many.mtl\n" + groups + "f 1 2 3\n")); }).find("materials"),
              std::string::npos);
    // glTF: the budget is paid before an accessor is read.
    dir.write("side.bin", floats({0, 0, 0, 1, 0, 0, 0, 1, 0}));
    SceneLoadOptions two;
    two.maxVertices = 2;
    EXPECT_NE(inputErrorOf([&] { loadScene(dir.write("g.gltf", gltfWith(kAccessor, kView)), two); }).find("more than 2 vertices"),
              std::string::npos);
}

TEST(SceneHostile, namesWithNewlinesAndEscapeCodesAreEscapedInMessages) {
    TempDir dir;
    const std::string nasty = "a\nb\x1b[31mc";
    const std::string p = dir.write(nasty + ".obj", "mtllib " + nasty + ".mtl\nv 0 0 0\n");
    const std::string msg = inputErrorOf([&] { loadScene(p); });
    EXPECT_NE(msg.find("a\\x0ab\\x1b[31mc.obj: "), std::string::npos) << msg;
    for (char c : msg) EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20 || c == 0x7f) << msg;
    const Scene s = loadScene(dir.write(nasty + "2.obj", "mtllib x\x1b]0;owned\x07.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_NE(s.warnings[0].find("x\\x1b]0;owned\\x07.mtl"), std::string::npos) << s.warnings[0];
    EXPECT_EQ(s.warnings[0].find('\n'), std::string::npos);
    dir.write("side.bin", floats({0, 0, 0, 1, 0, 0, 0, 1, 0}));
    std::string g = gltfWith(kAccessor, kView);
    g.replace(g.find("side.bin"), 8, "no\\nsuch\\u001b.bin");  // JSON escapes: a newline and ESC
    const std::string gmsg = inputErrorOf([&] { loadScene(dir.write("n.gltf", g)); });
    EXPECT_NE(gmsg.find("'no\\x0asuch\\x1b.bin'"), std::string::npos) << gmsg;
}

}  // namespace
}  // namespace envlight
