#include "output.h"

#include "core/io/output_file.h"
#include "core/lights/export.h"

namespace envlight::py {

void writeTextFile(const std::string& path, const std::string& text) {
    // The one output writer (core/io/output_file.h), as the CLI's: OutputError, which the
    // module's translator raises as InputError.
    writeOutputFile(path, text);
}

std::string exportFormatList() {
    std::string s;
    for (const ExportFormat& f : kExportFormats) s += std::string(s.empty() ? "'" : ", '") + f.name + "'";
    return s;
}

}  // namespace envlight::py
