// libFuzzer target for the scene loaders: Wavefront OBJ with an MTL library, glTF (.gltf) with an
// external buffer, and GLB, through loadScene() with its real file handling. tinyobjloader and
// tinygltf are compiled into this instrumented build (tools/fuzz/scene_libraries.cpp).
//
// Input: byte 0 picks the format (% 3: OBJ, glTF, GLB); the rest is the scene file, optionally
// followed by "\n=SIDE=\n" and the bytes of a second file, written as both side.mtl and side.bin
// next to the scene (what the seeds' mtllib and buffer uri name).
//
// Contract under test: any input either loads into a consistent scene (triangles, every index in
// range, one unit normal per vertex, finite positions, materials in range, the budget kept) or
// throws InputError with one line that starts with the scene's path. Anything else is a finding:
// another exception escaping, a crash or sanitizer report, a hang (-timeout), or a large
// allocation (-rss_limit_mb / -malloc_limit_mb; the budget here is small, so nothing big is
// legitimate).
//
//   CC=clang CXX=clang++ cmake -S . -B /tmp/build-fuzz -G Ninja -DENVLIGHT_VULKAN=OFF -DENVLIGHT_FUZZ=ON
//   cmake --build /tmp/build-fuzz --target fuzz_scene
//   mkdir -p /tmp/fuzz-scene-work
//   /tmp/build-fuzz/fuzz_scene /tmp/fuzz-scene-work tools/fuzz/scene_corpus -dict=tools/fuzz/scene.dict
//       -max_total_time=600 -rss_limit_mb=2048 -malloc_limit_mb=512 -timeout=10
// (The seeds in tools/fuzz/scene_corpus come from tools/fuzz/make_scene_corpus.py.)
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "core/io/envmap_io.h"
#include "core/scene/scene.h"

namespace {

namespace fs = std::filesystem;

// The fuzzer's private folder, removed at exit (a plain buffer: no destructor runs before that).
char gWorkDir[4096];

const fs::path& workDir() {
    static const fs::path dir = [] {
        const std::string t = (fs::temp_directory_path() / "envlight_fuzz_scene_XXXXXX").string();
        if (t.size() >= sizeof gWorkDir) __builtin_trap();
        std::memcpy(gWorkDir, t.c_str(), t.size() + 1);
        if (!::mkdtemp(gWorkDir)) __builtin_trap();
        std::atexit([] {
            std::error_code ec;
            fs::remove_all(gWorkDir, ec);
        });
        return fs::path(gWorkDir);
    }();
    return dir;
}

void writeFile(const fs::path& p, std::string_view bytes) {
    std::ofstream(p, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
}

void check(bool ok) {
    if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size == 0) return 0;
    static const char* const kExt[3] = {".obj", ".gltf", ".glb"};
    const std::string_view all(reinterpret_cast<const char*>(data) + 1, size - 1);
    const size_t cut = all.find("\n=SIDE=\n");
    const std::string_view main = all.substr(0, cut);
    const fs::path scenePath = workDir() / (std::string("scene") + kExt[data[0] % 3]);
    for (const char* ext : kExt) fs::remove(workDir() / (std::string("scene") + ext));
    writeFile(scenePath, main);
    for (const char* side : {"side.mtl", "side.bin"}) {
        if (cut == std::string_view::npos) fs::remove(workDir() / side);
        else writeFile(workDir() / side, all.substr(cut + 8));
    }

    envlight::SceneLoadOptions options;
    options.maxTriangles = 200'000;
    options.maxVertices = 200'000;
    options.maxMeshes = 1'000;
    options.maxNodeVisits = 10'000;
    const std::string path = scenePath.string();
    try {
        const envlight::Scene s = envlight::loadScene(path, options);
        check(s.triangleCount() > 0 && s.triangleCount() <= options.maxTriangles);
        check(!s.materials.empty() && s.meshes.size() <= options.maxMeshes);
        check(!s.inputFiles.empty() && s.inputFiles[0] == fs::canonical(scenePath).string());
        for (const envlight::Mesh& m : s.meshes) {
            check(m.indices.size() % 3 == 0 && m.normals.size() == m.positions.size());
            check(m.material < s.materials.size());
            for (uint32_t i : m.indices) check(i < m.positions.size());
            for (const auto& p : m.positions) check(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
            for (const auto& n : m.normals) check(std::fabs(n.x * n.x + n.y * n.y + n.z * n.z - 1.0f) < 1e-3f);
        }
        for (const envlight::Material& mat : s.materials)
            for (float v : {mat.baseColor.x, mat.baseColor.y, mat.baseColor.z, mat.roughness, mat.metallic, mat.specular})
                check(v >= 0.0f && v <= 1.0f);
    } catch (const envlight::InputError& e) {
        check(std::strncmp(e.what(), (path + ": ").c_str(), path.size() + 2) == 0);
        check(std::strchr(e.what(), '\n') == nullptr);
    }
    return 0;
}
