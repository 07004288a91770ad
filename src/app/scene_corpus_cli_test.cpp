// A generated corpus of hostile scene files run through `envlight render --scene F` as a user
// would, under an 8 GB address-space limit: every file exits 0 (rendered) or 1 (one error line)
// within 60 s, writes no output when it fails, and leaves no temporary file behind. The kinds:
// truncations of valid OBJ / glTF / GLB files at many lengths, bit flips, wrapped byte ranges,
// deep and exponential node hierarchies, deep JSON, references that are FIFOs, devices,
// oversized, outside the scene's folder or symlink loops, huge faces and counts, and names with
// newlines and escape codes.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "app/cli_test_util.h"
#include "core/scene/scene.h"
#include "core/scene/scene_test_util.h"

namespace envlight {
namespace {

namespace fs = std::filesystem;
using envlight::testing::CliRun;
using envlight::testing::runCli;
using test::base64;

std::string le32(uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); }
std::string bytesOf(const std::vector<float>& f) { return std::string(reinterpret_cast<const char*>(f.data()), f.size() * 4); }

// Positions of a unit quad (4 VEC3), normals (4 VEC3), indices (6 uint16 + 4 bytes padding).
std::string quadBuffer() {
    std::string b = bytesOf({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}) + bytesOf({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1});
    const uint16_t idx[8] = {0, 1, 2, 0, 2, 3, 0, 0};
    return b + std::string(reinterpret_cast<const char*>(idx), sizeof idx);
}

// `uri` empty: no uri (the GLB's own BIN chunk). `nodes` and `extra` are spliced in.
std::string quadGltf(const std::string& uri, const std::string& accessor0 = "",
                     const std::string& nodes = R"([{"mesh":0,"translation":[0,0.5,0]}])", const std::string& extra = "") {
    const std::string acc0 = accessor0.empty() ? R"({"bufferView":0,"componentType":5126,"count":4,"type":"VEC3"})" : accessor0;
    return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":)" + nodes +
           R"(,"meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1},"indices":2,"material":0}]}],)"
           R"("materials":[{"pbrMetallicRoughness":{"baseColorFactor":[0.8,0.3,0.2,1],"roughnessFactor":0.5}}],)"
           R"("accessors":[)" + acc0 + R"(,{"bufferView":1,"componentType":5126,"count":4,"type":"VEC3"},)"
           R"({"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}],)"
           R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":48},)"
           R"({"buffer":0,"byteOffset":96,"byteLength":12}],"buffers":[{"byteLength":112)" +
           (uri.empty() ? std::string() : R"(,"uri":")" + uri + "\"") + "}]" + extra + "}";
}

std::string glb(std::string json, std::string bin) {
    json.append((4 - json.size() % 4) % 4, ' ');
    bin.append((4 - bin.size() % 4) % 4, '\0');
    const std::string chunks = le32(uint32_t(json.size())) + "JSON" + json + le32(uint32_t(bin.size())) + std::string("BIN\0", 4) + bin;
    return "glTF" + le32(2) + le32(uint32_t(12 + chunks.size())) + chunks;
}

const char* kObj =
    "mtllib m.mtl\no box\nv -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nv 0 1.5 0\nvn 0 1 0\n"
    "usemtl red\nf 1//1 2//1 3//1 4//1\nusemtl grey\nf 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5 2 3\n";
const char* kMtl = "newmtl red\nKd 0.8 0.1 0.1\nPr 0.4\nnewmtl grey\nKd 0.5 0.5 0.5\nillum 1\n";

// Each case is a folder of its own: the scene file and whatever it refers to.
struct Case {
    fs::path scene;
    std::string extraArgs;
    int expect = -1;  // the exit code it must give, or -1: 0 or 1
};

class Corpus {
public:
    explicit Corpus(const fs::path& root) : root_(root) {}
    fs::path folder() {
        const fs::path f = root_ / ("c" + std::to_string(cases.size()));
        fs::create_directories(f);
        return f;
    }
    // A scene file `name` with contents; side files are written into folder() by the caller first.
    void add(const fs::path& f, const std::string& name, const std::string& bytes, const std::string& args = "", int expect = -1) {
        std::ofstream(f / name, std::ios::binary) << bytes;
        cases.push_back({f / name, args, expect});
    }
    void addFile(const std::string& name, const std::string& bytes, int expect = -1, const std::string& args = "") {
        add(folder(), name, bytes, args, expect);
    }
    std::vector<Case> cases;

private:
    fs::path root_;
};

void sparse(const fs::path& p, uint64_t bytes) {
    std::ofstream(p, std::ios::binary).put('v');
    fs::resize_file(p, bytes);
}

void addHostileCorpus(Corpus& c, const fs::path& outside) {
    const std::string bin = quadBuffer();
    const std::string gltfExt = quadGltf("b.bin");
    const std::string gltfData = quadGltf("data:application/octet-stream;base64," + base64(bin));
    const std::string glbFile = glb(quadGltf(""), bin);

    // Valid files, then truncated at 24 lengths each (the empty file included), then bit flips.
    struct Base {
        std::string name, bytes;
        bool obj, external;
    };
    const std::vector<Base> bases = {{"s.obj", kObj, true, false}, {"s.gltf", gltfExt, false, true},
                                     {"d.gltf", gltfData, false, false}, {"s.glb", glbFile, false, false}};
    auto withSides = [&](const Base& b) {
        const fs::path f = c.folder();
        if (b.obj) std::ofstream(f / "m.mtl") << kMtl;
        if (b.external) std::ofstream(f / "b.bin", std::ios::binary) << bin;
        return f;
    };
    for (const Base& b : bases) c.add(withSides(b), b.name, b.bytes, "", 0);
    for (const Base& b : bases)
        for (int k = 0; k < 24; ++k) c.add(withSides(b), b.name, b.bytes.substr(0, b.bytes.size() * size_t(k) / 24));
    std::mt19937 rng(8);
    for (const Base& b : bases)
        for (int k = 0; k < 10; ++k) {
            std::string s = b.bytes;
            for (int flips = 1 + k % 4; flips > 0; --flips) s[rng() % s.size()] ^= char(1 << (rng() % 8));
            c.add(withSides(b), b.name, s);
        }
    // Truncated side files.
    for (size_t len : {size_t(0), size_t(40), bin.size() - 1}) {
        const fs::path f = c.folder();
        std::ofstream(f / "b.bin", std::ios::binary) << bin.substr(0, len);
        c.add(f, "s.gltf", gltfExt);
    }
    for (size_t len : {size_t(0), size_t(7), std::string(kMtl).size() / 2}) {
        const fs::path f = c.folder();
        std::ofstream(f / "m.mtl") << std::string(kMtl).substr(0, len);
        c.add(f, "s.obj", kObj);
    }

    // Byte ranges that wrap around 64 bits, overlong counts and strides, bad indices.
    for (const std::string acc : {R"({"bufferView":0,"byteOffset":18446744073709551600,"componentType":5126,"count":4,"type":"VEC3"})",
                                  R"({"bufferView":0,"componentType":5126,"count":1537228672809129302,"type":"VEC3"})",
                                  R"({"bufferView":0,"componentType":5126,"count":4294967297,"type":"VEC3"})",
                                  R"({"bufferView":0,"componentType":5126,"count":-1,"type":"VEC3"})",
                                  R"({"bufferView":7,"componentType":5126,"count":4,"type":"VEC3"})",
                                  R"({"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","sparse":{"count":1}})"}) {
        c.addFile("w.glb", glb(quadGltf("", acc), bin), 1);
    }
    {
        std::string s = quadGltf("");
        s.replace(s.find(R"("byteOffset":96,"byteLength":12)"), 31, R"("byteOffset":18446744073709551608,"byteLength":16)");
        c.addFile("v.glb", glb(s, bin), 1);
        std::string bad = bin;
        bad[96] = char(200);  // index 200 of 4 vertices
        c.addFile("i.glb", glb(quadGltf(""), bad), 1);
    }
    // Hierarchies: a 40k-deep chain (loads), a DAG of 2^40 paths, a cycle.
    std::string chain = "[";
    for (int i = 0; i < 40000; ++i) chain += i + 1 < 40000 ? R"({"children":[)" + std::to_string(i + 1) + "]}," : R"({"mesh":0}])";
    c.addFile("chain.glb", glb(quadGltf("", "", chain), bin), 0);
    std::string dag = "[";
    for (int i = 0; i < 40; ++i) dag += R"({"mesh":0,"children":[)" + std::to_string(i + 1) + "," + std::to_string(i + 1) + "]},";
    c.addFile("dag.glb", glb(quadGltf("", "", dag + R"({"mesh":0}])"), bin), 1);
    c.addFile("cycle.glb", glb(quadGltf("", "", R"([{"mesh":0,"children":[1]},{"children":[0]}])"), bin), 1);
    // Deep JSON, in a .gltf and in a GLB.
    const std::string deep = R"(,"extras":)" + std::string(20000, '[') + std::string(20000, ']');
    c.addFile("deep.glb", glb(quadGltf("", "", R"([{"mesh":0}])", deep), bin), 1);
    c.addFile("deep.gltf", quadGltf("data:application/octet-stream;base64," + base64(bin), "", R"([{"mesh":0}])", deep), 1);
    c.addFile("open.gltf", std::string(100000, '{'), 1);
    // GLB headers that lie.
    std::string lie = glbFile;
    lie.replace(12, 4, le32(0xffffffffu));
    c.addFile("lie1.glb", lie);
    lie = glbFile;
    lie.replace(8, 4, le32(0xfffffff0u));
    c.addFile("lie2.glb", lie);

    // References: FIFO, device, folder, ".", oversized, empty, outside, absolute, symlink loop.
    const std::vector<std::string> refs = {"fifo", "zero", "folder", ".", "huge", "empty", "../../outside.bin", outside.string(),
                                           "loop", "dangling", "no such file"};
    for (const std::string& ref : refs) {
        for (int kind = 0; kind < 2; ++kind) {
            const fs::path f = c.folder();
            ::mkfifo((f / "fifo").c_str(), 0600);
            ::mknod((f / "zero").c_str(), S_IFCHR | 0600, makedev(1, 5));  // a private /dev/zero (root only)
            fs::create_directory(f / "folder");
            sparse(f / "huge", kMaxReferencedFileBytes + 1);
            std::ofstream(f / "empty").flush();
            fs::create_symlink("loop", f / "loop");
            fs::create_symlink("nowhere", f / "dangling");
            // A missing MTL file is only a warning; everything else here is an error.
            const int expect = kind == 0 && ref == "no such file" ? 0 : 1;
            if (kind == 0) c.add(f, "r.obj", "mtllib " + ref + "\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "", expect);
            else c.add(f, "r.gltf", quadGltf(ref), "", expect);
        }
    }
    {
        const fs::path f = c.folder();  // allowed outside, but a FIFO is still refused
        ::mkfifo((outside.parent_path() / "outside.fifo").c_str(), 0600);
        c.add(f, "a.gltf", quadGltf((outside.parent_path() / "outside.fifo").string()), "--scene-refs-anywhere", 1);
        c.add(c.folder(), "ok.gltf", quadGltf(outside.string()), "--scene-refs-anywhere", 0);
    }
    // The scene file itself: FIFO, device, folder, oversized, empty, wrong extension.
    {
        const fs::path f = c.folder();
        ::mkfifo((f / "fifo.obj").c_str(), 0600);
        c.cases.push_back({f / "fifo.obj", "", 1});
        if (::mknod((f / "zero.glb").c_str(), S_IFCHR | 0600, makedev(1, 5)) == 0) c.cases.push_back({f / "zero.glb", "", 1});
        fs::create_directory(f / "dir.gltf");
        c.cases.push_back({f / "dir.gltf", "", 1});
        sparse(f / "huge.obj", kMaxSceneFileBytes + 1);
        c.cases.push_back({f / "huge.obj", "", 1});
        c.add(f, "e.obj", "", "", 1);
        c.add(f, "x.fbx", kObj, "", 1);
    }
    // Big faces and counts: a face of a million corners, a million-line file of one-byte "v"s,
    // more triangles than the limit in a few bytes a triangle, non-finite and overflowing numbers.
    std::string face = "f", verts;
    for (int i = 0; i < 1000000; ++i) {
        const double a = 6.283185307179586 * i / 1e6;
        verts += "v " + std::to_string(std::cos(a)) + " 0 " + std::to_string(std::sin(a)) + "\n";
        face += " " + std::to_string(i + 1);
    }
    c.addFile("bigface.obj", verts + face + "\n", 0);
    std::string many;
    for (int i = 0; i < 8100000; ++i) many += "v\n";
    c.addFile("manyv.obj", many, 1);
    std::string tris = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    for (int i = 0; i < 2700000; ++i) tris += "f 1 2 3 1 2 3\n";
    c.addFile("manyf.obj", tris, 1);
    c.addFile("nan.obj", "v nan nan nan\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n");
    c.addFile("ints.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\nf -2147483648 1 2\n");
    c.addFile("nul.obj", std::string("v 0 0 0\nv 1 0 0\0\nv 0 1 0\nf 1 2 3\n", 36));
    c.addFile("bom.obj", "\xef\xbb\xbfv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    c.addFile("cr.obj", "v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\rg a\rg b\r");
    {
        const fs::path f = c.folder();
        std::string mtl;
        for (int i = 0; i < 70000; ++i) mtl += "newmtl m\n";
        std::ofstream(f / "m.mtl") << mtl << "Kd nan 1e99 -5\nPr inf\n";
        c.add(f, "mats.obj", kObj, "", 1);
    }
    c.addFile("garbage.gltf", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16));
    c.addFile("points.gltf", [&] {
        std::string s = gltfData;
        s.replace(s.find(R"("indices":2)"), 11, R"("mode":0)");
        return s;
    }());
    // Names with a newline and an escape code.
    const fs::path nasty = c.folder() / "new\nline\x1b[31m";
    fs::create_directories(nasty);
    std::ofstream(nasty / "m\x1b]0;t\x07.mtl") << kMtl;
    c.add(nasty, "bad\n\x1b[2J.obj", "mtllib m\x1b]0;t\x07.mtl\nmtllib gone\x1b[5m.mtl\nv 0 0 0\nf 1 2 3\n", "", 1);
    c.add(nasty, "good\x1b[1m.obj", kObj, "", 0);
}

TEST(SceneCorpusCli, everyHostileSceneExitsZeroOrOneInTimeWithinEightGigabytesAndLeavesNoStrayFile) {
    test::TempDir dir;
    const fs::path outside = dir.path / "outside.bin";
    std::ofstream(outside, std::ios::binary) << quadBuffer();
    Corpus corpus(dir.path / "corpus");
    addHostileCorpus(corpus, outside);
    ASSERT_GE(corpus.cases.size(), 150u);
    fs::create_directory(dir.path / "out");
    int rendered = 0;
    for (size_t i = 0; i < corpus.cases.size(); ++i) {
        const Case& k = corpus.cases[i];
        const fs::path out = dir.path / "out" / ("r" + std::to_string(i) + ".png");
        const std::string quoted = "'" + k.scene.string() + "'";  // no case name holds a quote
        const CliRun r = runCli("render builtin:sky:64x32 -n 2 --hard --shadow-res 64 --size 32x24 --scene " + quoted + " " +
                                    k.extraArgs + " -o '" + out.string() + "'",
                                "ulimit -v 8388608 && timeout 60");
        SCOPED_TRACE(k.scene.string() + ": " + r.out);
        ASSERT_TRUE(r.code == 0 || r.code == 1) << "exit " << r.code;
        if (k.expect >= 0) {
            EXPECT_EQ(r.code, k.expect);
        }
        EXPECT_EQ(fs::exists(out), r.code == 0);
        rendered += r.code == 0;
        for (char ch : r.out) EXPECT_FALSE(ch == '\x1b' || ch == '\r' || ch == '\x07') << "a raw control character";
        if (r.code == 1) {
            const size_t last = r.out.rfind('\n', r.out.size() - 2);
            EXPECT_EQ(r.out.compare(last == std::string::npos ? 0 : last + 1, 10, "envlight: "), 0);
        }
    }
    // The valid files and their harmless variants render; the rest fail cleanly.
    EXPECT_GE(rendered, 10);
    EXPECT_LT(rendered, int(corpus.cases.size()) - 50);
    // Nothing but the inputs and the rendered images: no temporary or partial file anywhere.
    int images = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir.path / "out")) {
        EXPECT_EQ(e.path().extension(), ".png") << e.path();
        ++images;
    }
    EXPECT_EQ(images, rendered);
    for (const auto& e : fs::recursive_directory_iterator(dir.path / "corpus"))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

}  // namespace
}  // namespace envlight
