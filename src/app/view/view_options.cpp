#include "app/view/view_options.h"

#include <filesystem>

namespace envlight::view {

std::string screenshotPath(const std::string& path, int count, size_t countsTotal) {
    if (countsTotal <= 1) return path;
    const std::filesystem::path p(path);
    return (p.parent_path() / (p.stem().string() + "_" + std::to_string(count) + p.extension().string())).string();
}

}  // namespace envlight::view
