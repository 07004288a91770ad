// Scene description: the embedded scene's shape, the OBJ / glTF loaders (materials, normals,
// node transforms), their errors, and the camera checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <glm/geometric.hpp>

#include "core/io/envmap_io.h"
#include "core/scene/scene.h"
#include "core/scene/scene_test_util.h"

namespace envlight {
namespace {

namespace fs = std::filesystem;

using test::TempDir;
using test::inputErrorOf;

using test::base64;

// One triangle in the XZ plane (normal +-Y), no normals, indexed, with a node that translates
// by (10, 0, 0), scales by 2 and uses material 0 (baseColor 0.2 0.4 0.6, roughness 0.3, metal 1).
std::string triangleGltf() {
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 0, 1};
    const uint16_t idx[3] = {0, 1, 2};
    std::string buf(reinterpret_cast<const char*>(pos), sizeof pos);
    buf.append(reinterpret_cast<const char*>(idx), sizeof idx);
    buf.append(2, '\0');  // pad to 4 bytes
    return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
 "nodes":[{"translation":[10,0,0],"scale":[2,2,2],"mesh":0}],
 "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,"material":0}]}],
 "materials":[{"pbrMetallicRoughness":{"baseColorFactor":[0.2,0.4,0.6,1],"roughnessFactor":0.3,"metallicFactor":1}}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,0,1]},
              {"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}],
 "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}],
 "buffers":[{"byteLength":44,"uri":"data:application/octet-stream;base64,)" +
           base64(buf) + R"("}]})";
}

TEST(Scene, defaultSceneHasGroundAndFiveClosedObjectsWithMixedMaterials) {
    const Scene s = makeDefaultScene();
    EXPECT_EQ(s.source, "builtin:default");
    ASSERT_EQ(s.meshes.size(), 6u);
    EXPECT_GT(s.triangleCount(), 5000u);
    EXPECT_LT(s.triangleCount(), 30000u);
    bool metal = false, glossyDielectric = false, diffuse = false;
    for (const Material& m : s.materials) {
        metal |= m.metallic == 1.0f && m.roughness > 0.2f && m.roughness < 0.6f;
        glossyDielectric |= m.metallic == 0.0f && m.roughness < 0.3f;
        diffuse |= m.metallic == 0.0f && m.roughness == 1.0f && m.baseColor == glm::vec3(0.8f);
    }
    EXPECT_TRUE(metal && glossyDielectric && diffuse);
    for (const Mesh& m : s.meshes) {
        ASSERT_EQ(m.indices.size() % 3, 0u);
        ASSERT_EQ(m.normals.size(), m.positions.size());
        EXPECT_LT(m.material, s.materials.size());
        for (uint32_t i : m.indices) ASSERT_LT(i, m.positions.size());
        for (const glm::vec3& n : m.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f);
        // Objects rest on the ground: nothing below it.
        for (const glm::vec3& p : m.positions) ASSERT_GE(p.y, -1e-5f);
    }
    EXPECT_FLOAT_EQ(s.boundsMin.y, 0.0f);
    EXPECT_FLOAT_EQ(s.boundsMin.x, -200.0f);
    EXPECT_FLOAT_EQ(s.boundsMax.x, 200.0f);
    EXPECT_GT(s.boundsMax.y, 1.0f);
}

TEST(Scene, defaultSceneWindingAgreesWithVertexNormals) {
    for (const Mesh& m : makeDefaultScene().meshes)
        for (size_t t = 0; t < m.indices.size(); t += 3) {
            const glm::vec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]], c = m.positions[m.indices[t + 2]];
            const glm::vec3 g = glm::cross(b - a, c - a);
            ASSERT_GE(glm::dot(g, m.normals[m.indices[t]] + m.normals[m.indices[t + 1]] + m.normals[m.indices[t + 2]]), 0.0f);
        }
}

TEST(Scene, defaultCameraIsValidAndLooksAtTheObjects) {
    const Scene s = makeDefaultScene();
    const Camera c = defaultCamera(s, 320, 180);
    EXPECT_EQ(c.width, 320);
    EXPECT_EQ(c.height, 180);
    EXPECT_NO_THROW(validateCamera(c, s));
    EXPECT_GT(c.eye.y, 1.0);  // above the ground, looking down at it
}

TEST(Scene, cameraChecksRejectBadFovSizeDirectionsAndEyeInsideAnObject) {
    const Scene s = makeDefaultScene();
    const Camera good = defaultCamera(s, 160, 90);
    auto bad = [&](auto edit) {
        Camera c = good;
        edit(c);
        return inputErrorOf([&] { validateCamera(c, s); });
    };
    EXPECT_NE(bad([](Camera& c) { c.fovYDegrees = 0; }).find("fov"), std::string::npos);
    EXPECT_NE(bad([](Camera& c) { c.fovYDegrees = -5; }).find("fov"), std::string::npos);
    EXPECT_NE(bad([](Camera& c) { c.fovYDegrees = 180; }).find("fov"), std::string::npos);
    EXPECT_NE(bad([](Camera& c) { c.fovYDegrees = NAN; }).find("non-finite"), std::string::npos);
    EXPECT_NE(bad([](Camera& c) { c.width = 0; }).find("size"), std::string::npos);
    EXPECT_NE(bad([](Camera& c) { c.height = -1; }).find("size"), std::string::npos);
    EXPECT_NE(bad([](Camera& c) { c.target = c.eye; }).find("same point"), std::string::npos);
    EXPECT_NE(bad([](Camera& c) { c.up = c.target - c.eye; }).find("parallel"), std::string::npos);
    EXPECT_NE(bad([](Camera& c) { c.up = {0, 0, 0}; }).find("parallel"), std::string::npos);
    // Inside the sphere (centre -1.7, 0.8, 0.6, radius 0.8), the bowl's wall is thin, the box.
    EXPECT_NE(bad([](Camera& c) { c.eye = {-1.7, 0.8, 0.6}; }).find("inside closed mesh 1"), std::string::npos);
    EXPECT_NE(bad([](Camera& c) { c.eye = {1.9, 0.5, 0.0}; }).find("inside closed mesh 3"), std::string::npos);
    // Inside the bowl's cavity (open at the top) is outside the solid: allowed. Likewise
    // under the arch and below the (open) ground.
    EXPECT_EQ(bad([](Camera& c) { c.eye = {-0.2, 0.6, -1.1}; }), "");
    EXPECT_EQ(bad([](Camera& c) { c.eye = {1.6, 0.5, -2.0}; }), "");
    EXPECT_EQ(bad([](Camera& c) { c.eye = {0, -1, 9}; }), "");
}

TEST(Scene, objWithMtlMapsKdPrPmAndKeepsDefaultsWherePrPmAreAbsent) {
    TempDir dir;
    dir.write("m.mtl",
              "newmtl shiny\nKd 0.1 0.2 0.3\nPr 0.25\nPm 1\n"
              "newmtl plain\nKd 0.5 0.5 0.5\nKs 1 1 1\n");
    const std::string obj = dir.write("t.obj",
                                      "mtllib m.mtl\n"
                                      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                      "vn 0 0 1\n"
                                      "usemtl shiny\nf 1//1 2//1 3//1\n"
                                      "usemtl plain\nf 1//1 3//1 4//1\n");
    const Scene s = loadScene(obj);
    EXPECT_EQ(s.source, obj);
    EXPECT_TRUE(s.warnings.empty());
    ASSERT_EQ(s.meshes.size(), 2u);
    EXPECT_EQ(s.triangleCount(), 2u);
    bool sawShiny = false, sawPlain = false;
    for (const Mesh& m : s.meshes) {
        const Material& mat = s.materials.at(m.material);
        if (mat.metallic == 1.0f) {
            sawShiny = true;
            EXPECT_FLOAT_EQ(mat.roughness, 0.25f);
            EXPECT_FLOAT_EQ(mat.baseColor.y, 0.2f);
        } else {
            sawPlain = true;
            EXPECT_FLOAT_EQ(mat.roughness, 1.0f);  // no Pr: the default, not tinyobj's 0
            EXPECT_FLOAT_EQ(mat.baseColor.x, 0.5f);
        }
        for (const glm::vec3& n : m.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
    }
    EXPECT_TRUE(sawShiny && sawPlain);
    EXPECT_EQ(s.boundsMax, glm::vec3(1, 1, 0));
}

// The MTL spec's illum 0 and 1 have no highlight, and Ks 0 0 0 is a zero highlight: those load as
// pure Lambert (specular 0); illum 2 with a non-zero Ks, or a material stating neither (tinyobj
// fills both with 0 then), keeps the usual coat (specular 1).
TEST(Scene, mtlIllumZeroOrOneOrBlackKsLoadsAsPureLambert) {
    TempDir dir;
    dir.write("m.mtl",
              "newmtl i0\nKd 0.5 0.5 0.5\nKs 1 1 1\nillum 0\n"
              "newmtl i1\nKd 0.5 0.5 0.5\nillum 1\n"
              "newmtl ks0\nKd 0.5 0.5 0.5\nKs 0 0 0\nillum 2\n"
              "newmtl i2\nKd 0.5 0.5 0.5\nKs 0.5 0.5 0.5\nillum 2\n"
              "newmtl bare\nKd 0.5 0.5 0.5\n");
    std::string obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvn 0 0 1\n";
    for (const char* name : {"i0", "i1", "ks0", "i2", "bare"}) obj += std::string("usemtl ") + name + "\nf 1//1 2//1 3//1\n";
    const Scene s = loadScene(dir.write("t.obj", obj));
    ASSERT_EQ(s.materials.size(), 6u);  // 0 is the default for faces without one
    const float expected[] = {1, 0, 0, 0, 1, 1};
    for (size_t i = 0; i < 6; ++i) EXPECT_EQ(s.materials[i].specular, expected[i]) << "material " << i;
}

TEST(Scene, objWithoutNormalsGetsSmoothNormalsAndAMissingMtlIsAWarning) {
    TempDir dir;
    // A quad folded along its diagonal: the shared vertices get the average of both faces.
    const std::string obj = dir.write("fold.obj",
                                      "mtllib nowhere.mtl\nv 0 0 0\nv 1 0 0\nv 0 0 1\nv 1 1 1\n"
                                      "f 1 3 2\nf 2 3 4\n");
    const Scene s = loadScene(obj);
    ASSERT_EQ(s.meshes.size(), 1u);
    ASSERT_EQ(s.meshes[0].positions.size(), 4u);  // welded by position
    EXPECT_EQ(s.warnings.size(), 1u);
    for (const glm::vec3& n : s.meshes[0].normals) EXPECT_NEAR(glm::length(n), 1.0f, 1e-6f);
    EXPECT_EQ(s.meshes[0].material, 0u);
    EXPECT_EQ(s.materials[0].roughness, 1.0f);
}

TEST(Scene, gltfAppliesNodeTransformsAndMetallicRoughnessFactors) {
    TempDir dir;
    const std::string path = dir.write("tri.gltf", triangleGltf());
    const Scene s = loadScene(path);
    ASSERT_EQ(s.meshes.size(), 1u);
    const Mesh& m = s.meshes[0];
    ASSERT_EQ(m.positions.size(), 3u);
    EXPECT_EQ(m.positions[1], glm::vec3(12, 0, 0));  // 2 * (1, 0, 0) + (10, 0, 0)
    EXPECT_EQ(m.positions[2], glm::vec3(10, 0, 2));
    for (const glm::vec3& n : m.normals) EXPECT_NEAR(std::abs(n.y), 1.0f, 1e-6f);  // computed
    const Material& mat = s.materials.at(m.material);
    EXPECT_FLOAT_EQ(mat.baseColor.z, 0.6f);
    EXPECT_FLOAT_EQ(mat.roughness, 0.3f);
    EXPECT_FLOAT_EQ(mat.metallic, 1.0f);
    EXPECT_EQ(s.boundsMin, glm::vec3(10, 0, 0));
}

// KHR_materials_specular's specularFactor becomes Material::specular (0: pure Lambert); absent,
// or not a finite number (hostile files), it is the default 1; out of [0, 1] it is clamped.
TEST(Scene, gltfSpecularFactorOfKhrMaterialsSpecularBecomesTheSpecularWeight) {
    TempDir dir;
    std::string gltf = triangleGltf();
    const std::string from = R"("materials":[{"pbrMetallicRoughness":{"baseColorFactor":[0.2,0.4,0.6,1],"roughnessFactor":0.3,"metallicFactor":1}}])";
    ASSERT_NE(gltf.find(from), std::string::npos);
    const std::pair<const char*, float> cases[] = {{"0", 0.0f}, {"0.25", 0.25f}, {"7", 1.0f}, {"-1", 0.0f},
                                                   {"\"zero\"", 1.0f}, {"[0]", 1.0f}, {"null", 1.0f}};
    for (const auto& [value, expected] : cases) {
        std::string g = gltf;
        g.replace(g.find(from), from.size(),
                  std::string(R"("extensionsUsed":["KHR_materials_specular"],"materials":[{"pbrMetallicRoughness":{"metallicFactor":0},)"
                              R"("extensions":{"KHR_materials_specular":{"specularFactor":)") + value + "}}}]");
        const Scene s = loadScene(dir.write("spec.gltf", g));
        ASSERT_EQ(s.materials.size(), 2u);
        EXPECT_EQ(s.materials[1].specular, expected) << value;
        EXPECT_EQ(s.materials[1].metallic, 0.0f);
    }
    EXPECT_EQ(loadScene(dir.write("plain.gltf", gltf)).materials[1].specular, 1.0f);
}

TEST(Scene, badSceneFilesAreOneLineInputErrorsNamingTheFile) {
    TempDir dir;
    const std::string missing = (dir.path / "missing.obj").string();
    const std::string empty = dir.write("empty.obj", "# nothing\nv 0 0 0\n");
    const std::string range = dir.write("range.obj", "v 0 0 0\nf 1 2 3\n");
    const std::string brokenGltf = dir.write("broken.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [");
    const std::string noGeometry = dir.write("nogeo.gltf", "{\"asset\":{\"version\":\"2.0\"}}");
    const std::string glbGarbage = dir.write("bad.glb", "glTF but not really");
    const std::string unsupported = dir.write("scene.fbx", "whatever");
    for (const std::string& p : {missing, empty, range, brokenGltf, noGeometry, glbGarbage, unsupported}) {
        const std::string msg = inputErrorOf([&] { loadScene(p); });
        EXPECT_NE(msg.find(p), std::string::npos) << p << ": " << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
    EXPECT_NE(inputErrorOf([&] { loadScene(empty); }).find("no triangles"), std::string::npos);
    EXPECT_NE(inputErrorOf([&] { loadScene(unsupported); }).find("unsupported"), std::string::npos);
}

TEST(Scene, computedNormalsAreAreaWeighted) {
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 0}};
    // Two faces share vertex 0: a large one in XZ (normal +-Y), a tiny one in XY.
    m.indices = {0, 2, 1, 0, 1, 3};
    m.positions[3] = {0, 0.01f, 0};
    computeVertexNormals(m);
    EXPECT_GT(std::abs(m.normals[0].y), 0.99f);  // dominated by the large face
    EXPECT_NEAR(std::abs(m.normals[3].z), 1.0f, 1e-6f);
}

}  // namespace
}  // namespace envlight
