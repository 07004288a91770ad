#include "output.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>

#include "core/io/envmap_io.h"
#include "core/lights/export.h"

namespace envlight::py {

void writeTextFile(const std::string& path, const std::string& text) {
    // The CLI's scheme (app/common.cpp writeFileAtomic, which lives in the Vulkan-side app
    // layer): a temporary beside the target, renamed over it; removed on any failure.
    // Issue 8 moves the one output writer into core/io; this then calls it.
    std::random_device rd;
    const std::string tmp = path + ".tmp-" + std::to_string(rd());
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError(path + ": cannot create output file (" + std::strerror(errno) + ")");
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    if (std::fclose(f) != 0 || !ok) {
        std::remove(tmp.c_str());
        throw InputError(path + ": write failed");
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw InputError(path + ": cannot rename the temporary file into place");
    }
}

std::string exportFormatList() {
    std::string s;
    for (const ExportFormat& f : kExportFormats) s += std::string(s.empty() ? "'" : ", '") + f.name + "'";
    return s;
}

}  // namespace envlight::py
