// Internals shared by the scene loaders (scene_io.cpp: the front door; obj_io.cpp; gltf_io.cpp).
// Not part of the public API: include core/scene/scene.h instead.
#pragma once

#include <cstdint>
#include <string>

#include "core/scene/scene.h"
#include "core/scene/scene_files.h"

namespace envlight::detail {

// A library message (several lines, any length) as one line of at most 300 characters.
std::string oneLine(const std::string& s);

// What a load may still allocate: meshes, vertices and triangles (instances counted) and glTF node
// visits, against SceneLoadOptions. Each take() comes before the allocation it pays for, and
// throws InputError naming the limit once the total would pass it.
class SceneBudget {
public:
    SceneBudget(const std::string& scene, const SceneLoadOptions& options) : scene_(scene), o_(options) {}
    void takeMesh(uint64_t vertices, uint64_t triangles);
    void takeNodeVisit();
    const SceneLoadOptions& options() const { return o_; }

private:
    const std::string& scene_;
    const SceneLoadOptions& o_;
    uint64_t meshes_ = 0, vertices_ = 0, triangles_ = 0, nodeVisits_ = 0;
};

Scene loadObj(SceneFiles& files, SceneBudget& budget);
Scene loadGltf(SceneFiles& files, SceneBudget& budget, bool binary);

}  // namespace envlight::detail
