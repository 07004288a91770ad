#include "core/scene/scene_files.h"

#include <algorithm>

#include "core/io/envmap_io.h"
#include "core/io/file_read.h"

namespace envlight::detail {

namespace fs = std::filesystem;

void sceneFail(const std::string& scene, const std::string& cause) {
    throw InputError(printable(scene) + ": " + printable(cause));
}

namespace {

fs::path canonicalOr(const fs::path& p, const fs::path& fallback) {
    std::error_code ec;
    fs::path c = fs::canonical(p, ec);
    return ec ? fallback : c;
}

// `p` (canonical) is `folder` (canonical) or lies below it.
bool inside(const fs::path& p, const fs::path& folder) {
    auto q = p.begin();
    for (auto f = folder.begin(); f != folder.end(); ++f, ++q)
        if (q == p.end() || *q != *f) return false;
    return true;
}

}  // namespace

SceneFiles::SceneFiles(const std::string& scenePath, const SceneLoadOptions& options)
    : scene_(scenePath), anywhere_(options.allowReferencesOutsideFolder) {
    // References are relative to the folder of the path as given (as every OBJ and glTF tool
    // resolves them), not to a symlinked scene file's target.
    const fs::path given = fs::absolute(fs::path(scenePath));
    folder_ = canonicalOr(given.parent_path(), given.parent_path().lexically_normal());
}

std::string SceneFiles::readScene() {
    const std::vector<uint8_t> bytes = readRegularFile(scene_, kMaxSceneFileBytes, scene_, "a scene file");
    opened_.push_back(canonicalOr(scene_, fs::absolute(scene_)).string());
    return std::string(bytes.begin(), bytes.end());
}

std::optional<std::string> SceneFiles::readReference(const std::string& reference, const std::string& what,
                                                     bool optional) {
    const std::string label = what + " '" + reference + "'";
    if (reference.empty()) sceneFail(scene_, label + ": empty file name");
    const fs::path ref(reference);
    const fs::path full = ref.is_absolute() ? ref : folder_ / ref;
    std::error_code ec;
    const fs::path real = fs::canonical(full, ec);
    if (ec) {
        if (optional && !fs::exists(fs::symlink_status(full, ec))) return std::nullopt;
        sceneFail(scene_, label + ": no such file (" + full.string() + ")");
    }
    if (!anywhere_ && !inside(real, folder_))
        sceneFail(scene_, label + " resolves to " + real.string() + ", outside the scene's folder " +
                              folder_.string() + " (--scene-refs-anywhere allows that)");
    std::vector<uint8_t> bytes;
    try {
        bytes = readRegularFile(real.string(), kMaxReferencedFileBytes, real.string(), "a file");
    } catch (const InputError& e) {
        // "<scene>: buffer 'x.bin': /abs/x.bin: not a regular file (a FIFO)"
        throw InputError(printable(scene_) + ": " + printable(label) + ": " + e.what());
    }
    referencedBytes_ += bytes.size();
    if (referencedBytes_ > kMaxReferencedTotalBytes)
        sceneFail(scene_, label + ": the files the scene refers to exceed " +
                              std::to_string(kMaxReferencedTotalBytes) + " bytes together");
    if (std::find(opened_.begin(), opened_.end(), real.string()) == opened_.end()) opened_.push_back(real.string());
    return std::string(bytes.begin(), bytes.end());
}

}  // namespace envlight::detail
