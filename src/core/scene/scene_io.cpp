// Scene loading's front door: dispatch by extension, the budget every loader pays from, the
// checks every loaded scene passes, and one InputError for anything else that goes wrong. The
// formats live in obj_io.cpp (Wavefront OBJ + MTL) and gltf_io.cpp (glTF 2.0, .gltf and .glb);
// the files they read come through scene_files.cpp.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <new>

#include "core/io/envmap_io.h"
#include "core/io/file_read.h"
#include "core/scene/scene.h"
#include "core/scene/scene_io_detail.h"

namespace envlight {
namespace detail {

std::string oneLine(const std::string& in) {
    std::string s = in;
    for (char& c : s)
        if (c == '\n' || c == '\r') c = ' ';
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s.size() > 300 ? s.substr(0, 300) + "..." : s;
}

namespace {
void charge(const std::string& scene, uint64_t& total, uint64_t amount, uint64_t limit, const char* what) {
    if (amount > limit || total > limit - amount)
        sceneFail(scene, std::string("more than ") + std::to_string(limit) + " " + what +
                             " (the scene limit; glTF instances count each time)");
    total += amount;
}
}  // namespace

void SceneBudget::takeMesh(uint64_t vertices, uint64_t triangles) {
    charge(scene_, meshes_, 1, o_.maxMeshes, "meshes");
    charge(scene_, vertices_, vertices, o_.maxVertices, "vertices");
    charge(scene_, triangles_, triangles, o_.maxTriangles, "triangles");
}

void SceneBudget::takeNodeVisit() { charge(scene_, nodeVisits_, 1, o_.maxNodeVisits, "glTF node visits"); }

}  // namespace detail

Scene loadScene(const std::string& path, const SceneLoadOptions& options) {
    using detail::sceneFail;
    const std::string ext = lowerExtension(path);
    Scene scene;
    detail::SceneFiles files(path, options);
    detail::SceneBudget budget(path, options);
    try {
        if (ext == ".obj") scene = detail::loadObj(files, budget);
        else if (ext == ".gltf") scene = detail::loadGltf(files, budget, false);
        else if (ext == ".glb") scene = detail::loadGltf(files, budget, true);
        else sceneFail(path, "unsupported scene format '" + ext + "' (expected .obj, .gltf or .glb)");
    } catch (const InputError&) {
        throw;
    } catch (const std::bad_alloc&) {
        sceneFail(path, "out of memory while loading the scene");
    } catch (const std::exception& e) {  // library exceptions (nlohmann::json, filesystem) never escape
        sceneFail(path, detail::oneLine(e.what()));
    }
    if (scene.triangleCount() == 0) sceneFail(path, "no triangles");
    for (const Mesh& m : scene.meshes)
        for (const glm::vec3& p : m.positions)
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) sceneFail(path, "non-finite vertex position");
    scene.computeBounds();
    scene.inputFiles = files.takeOpened();
    return scene;
}

}  // namespace envlight
