// The files a scene load reads: the scene file itself and the files it refers to (OBJ mtllib,
// glTF buffer and image uris), each read whole through readRegularFile (core/io/file_read.h)
// under the rules of scene.h's "Scene limits", and recorded for Scene::inputFiles.
// Internal to the scene loaders (scene_io.cpp, obj_io.cpp, gltf_io.cpp).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/scene/scene.h"

namespace envlight::detail {

// Throws InputError("<printable scene>: <cause>"); `cause` may quote file content (it is escaped).
[[noreturn]] void sceneFail(const std::string& scene, const std::string& cause);

class SceneFiles {
public:
    SceneFiles(const std::string& scenePath, const SceneLoadOptions& options);

    // The scene file: a regular file of 1..kMaxSceneFileBytes bytes.
    std::string readScene();

    // A file the scene refers to as `reference` (as written in the scene: relative to the scene
    // file's folder, or absolute). It must resolve (symlinks followed) inside that folder unless
    // the options allow any folder, and be a regular file of 1..kMaxReferencedFileBytes bytes;
    // all references together at most kMaxReferencedTotalBytes. Throws InputError naming the
    // scene, `what` ("material library", "buffer", "image") and the reference. A reference
    // that does not exist returns nullopt when `optional`, else throws too.
    std::optional<std::string> readReference(const std::string& reference, const std::string& what, bool optional);

    const std::string& scenePath() const { return scene_; }
    std::vector<std::string> takeOpened() { return std::move(opened_); }

private:
    std::string scene_;
    std::filesystem::path folder_;  // the scene file's folder, canonical
    bool anywhere_;
    uint64_t referencedBytes_ = 0;
    std::vector<std::string> opened_;
};

}  // namespace envlight::detail
