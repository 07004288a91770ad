// The files a scene load reads: every one recorded (Scene::inputFiles), and every reference
// (mtllib, buffer and image uris) held to the rules of scene.h: a regular file of bounded size,
// inside the scene's folder unless allowed, with errors that name the reference.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "core/scene/scene.h"
#include "core/scene/scene_test_util.h"

namespace envlight {
namespace {

namespace fs = std::filesystem;
using test::inputErrorOf;
using test::TempDir;

const char* kTriangleObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

// One triangle whose 36 position bytes are in the file `bufferUri`, with an image `imageUri`.
std::string externalGltf(const std::string& bufferUri, const std::string& imageUri = "") {
    std::string s = R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
 "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],
 "bufferViews":[{"buffer":0,"byteLength":36}],
 "buffers":[{"byteLength":36,"uri":")" + bufferUri + "\"}]";
    if (!imageUri.empty()) s += R"(,"images":[{"uri":")" + imageUri + "\"}]";
    return s + "}";
}

std::string triangleBytes() {
    const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    return std::string(reinterpret_cast<const char*>(p), sizeof p);
}

// A file of `bytes` bytes that takes no disk space.
std::string sparseFile(const TempDir& dir, const std::string& name, uint64_t bytes) {
    const std::string p = dir.write(name, "");
    if (::truncate(p.c_str(), off_t(bytes)) != 0) ADD_FAILURE() << "truncate " << p;
    return p;
}

TEST(SceneFiles, loadRecordsEveryFileItReadAsCanonicalPaths) {
    TempDir dir;
    dir.write("real/m.mtl", "newmtl a\nKd 1 0 0\n");
    const std::string obj = dir.write("real/t.obj", std::string("mtllib m.mtl\nusemtl a\n") + kTriangleObj);
    fs::create_directory_symlink(dir.path / "real", dir.path / "link");
    const Scene s = loadScene((dir.path / "link" / "t.obj").string());
    const fs::path real = fs::canonical(dir.path / "real");
    ASSERT_EQ(s.inputFiles.size(), 2u);
    EXPECT_EQ(s.inputFiles[0], (real / "t.obj").string());
    EXPECT_EQ(s.inputFiles[1], (real / "m.mtl").string());

    dir.write("g/tri.bin", triangleBytes());
    dir.write("g/tex.png", "not decoded: textures are not used");
    const Scene g = loadScene(dir.write("g/a.gltf", externalGltf("tri.bin", "tex.png")));
    const fs::path gdir = fs::canonical(dir.path / "g");
    EXPECT_EQ(g.inputFiles, (std::vector<std::string>{(gdir / "a.gltf").string(), (gdir / "tri.bin").string(),
                                                        (gdir / "tex.png").string()}));
    EXPECT_TRUE(makeDefaultScene().inputFiles.empty());
}

TEST(SceneFiles, referencesOutsideTheSceneFolderAreRefusedUnlessAllowed) {
    TempDir dir;
    dir.write("outside.mtl", "newmtl a\nKd 1 0 0\n");
    dir.write("outside.bin", triangleBytes());
    fs::create_directory(dir.path / "s");
    fs::create_symlink(dir.path / "outside.bin", dir.path / "s" / "link.bin");
    const std::string abs = (dir.path / "outside.bin").string();
    const std::vector<std::pair<std::string, std::string>> cases = {
        {dir.write("s/up.obj", std::string("mtllib ../outside.mtl\n") + kTriangleObj), "../outside.mtl"},
        {dir.write("s/up.gltf", externalGltf("../outside.bin")), "../outside.bin"},
        {dir.write("s/abs.gltf", externalGltf(abs)), abs},
        {dir.write("s/link.gltf", externalGltf("link.bin")), "link.bin"},  // a symlink leading out
    };
    for (const auto& [scene, ref] : cases) {
        const std::string msg = inputErrorOf([&] { loadScene(scene); });
        EXPECT_NE(msg.find(scene), std::string::npos) << msg;
        EXPECT_NE(msg.find("'" + ref + "'"), std::string::npos) << msg;
        EXPECT_NE(msg.find("outside the scene's folder"), std::string::npos) << msg;
        SceneLoadOptions anywhere;
        anywhere.allowReferencesOutsideFolder = true;
        EXPECT_EQ(loadScene(scene, anywhere).triangleCount(), 1u) << scene;
    }
}

TEST(SceneFiles, referencesMustBeRegularFilesOfBoundedSize) {
    TempDir dir;
    ASSERT_EQ(::mkfifo((dir.path / "fifo").c_str(), 0600), 0);
    fs::create_directory(dir.path / "folder");
    sparseFile(dir, "huge.bin", kMaxReferencedFileBytes + 1);
    dir.write("empty.bin", "");
    std::vector<std::pair<std::string, std::string>> refs = {
        {"fifo", "not a regular file (a FIFO)"},
        {"folder", "is a directory"},
        {".", "is a directory"},  // once "out of host memory", with no file name
        {"huge.bin", "larger than the limit"},
        {"empty.bin", "empty file"},
        {"nothing.bin", "no such file"},
    };
    // A private /dev/zero (root only, as CI runs): it never ends, so it must never be read.
    if (::mknod((dir.path / "zero").c_str(), S_IFCHR | 0600, makedev(1, 5)) == 0)
        refs.push_back({"zero", "not a regular file (a character device)"});
    for (const auto& [ref, cause] : refs) {
        for (const bool obj : {true, false}) {
            const std::string scene = obj ? dir.write("m_" + ref + ".obj", "mtllib " + ref + "\n" + kTriangleObj)
                                          : dir.write("b_" + ref + ".gltf", externalGltf(ref));
            if (obj && ref == "nothing.bin") {  // a missing MTL is a warning, not an error
                EXPECT_EQ(loadScene(scene).warnings.size(), 1u);
                continue;
            }
            const std::string msg = inputErrorOf([&] { loadScene(scene); });
            EXPECT_NE(msg.find(scene), std::string::npos) << msg;
            EXPECT_NE(msg.find("'" + ref + "'"), std::string::npos) << msg;
            EXPECT_NE(msg.find(cause), std::string::npos) << ref << (obj ? " obj: " : " gltf: ") << msg;
            EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
        }
    }
}

TEST(SceneFiles, theSceneFileMustBeARegularFileOfBoundedSize) {
    TempDir dir;
    ASSERT_EQ(::mkfifo((dir.path / "fifo.obj").c_str(), 0600), 0);
    fs::create_directory(dir.path / "folder.gltf");
    const std::vector<std::pair<std::string, std::string>> cases = {
        {(dir.path / "fifo.obj").string(), "not a regular file (a FIFO)"},
        {(dir.path / "folder.gltf").string(), "is a directory"},
        {sparseFile(dir, "huge.obj", kMaxSceneFileBytes + 1), "larger than the limit"},
        {sparseFile(dir, "huge.glb", kMaxSceneFileBytes + 1), "larger than the limit"},
    };
    for (const auto& [scene, cause] : cases) {
        const std::string msg = inputErrorOf([&] { loadScene(scene); });
        EXPECT_EQ(msg.rfind(scene + ": ", 0), 0u) << msg;
        EXPECT_NE(msg.find(cause), std::string::npos) << msg;
    }
}

}  // namespace
}  // namespace envlight
