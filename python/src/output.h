// Files the package writes: through the core's one atomic writer, as the CLI does.
#pragma once

#include <string>

namespace envlight::py {

// Writes `text` to `path` atomically (temporary file + rename); throws InputError.
void writeTextFile(const std::string& path, const std::string& text);
// "'json', 'gltf', 'pbrt', 'mitsuba'": the names of kExportFormats, for messages.
std::string exportFormatList();

}  // namespace envlight::py
