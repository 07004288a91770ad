// The one way envlight writes a file. Every output (PNG, EXR, JSON, glTF, pbrt, XML, CSV,
// Markdown, previews, contact sheets, screenshots) goes through OutputFile, with these rules
// (README "Outputs"):
//   - "-" is standard output, written directly.
//   - A symlink is followed to its final target; the link stays and the target is replaced.
//   - A character device or a FIFO (after symlinks) is opened and written directly: never
//     renamed over, never created, never truncated.
//   - A regular file (new or existing) is written to an unpredictable temporary in the target's
//     folder (O_CREAT | O_EXCL | O_NOFOLLOW, so a planted file or symlink is never followed or
//     reused), fsynced, renamed over the target, and the folder fsynced: readers see the old file
//     or the whole new one, never a part. The temporary's name is short (".envlight-" and 12
//     random characters) so any legal target name stays writable. An existing target's mode
//     is kept.
//   - A folder, a block device, a socket or a missing folder is an OutputError.
//   - Temporaries are registered with a handler for SIGINT, SIGTERM and SIGHUP that unlinks
//     them and then re-raises the signal with its default action (conventional exit status).
//   - Anything that fails throws OutputError: one line that names the path. Nothing partial is
//     left behind.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace envlight {

// An output that cannot be written (exit 1 in the CLI). One line; it names the path.
struct OutputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

enum class OutputKind {
    Stdout,   // "-"
    Replace,  // a regular file, new or existing: temporary + rename
    Direct,   // a character device or FIFO: written in place
};

struct OutputTarget {
    OutputKind kind = OutputKind::Replace;
    std::string path;      // as given
    std::string folder;    // Replace: the canonical folder of the final target
    std::string name;      // Replace: the final target's file name in `folder`
    std::string resolved;  // the final target after symlinks ("" for stdout)
};

// Follows symlinks (up to 40) to the final target and classifies it; checks that a Replace
// target's folder exists and is writable. Throws OutputError. Cheap: commands call it before
// their work starts, so a bad output fails fast.
OutputTarget resolveOutput(const std::string& path);

// Throws OutputError ("OUT: is the input file IN; refusing to overwrite it") if `output`
// resolves to the same file as one of `inputs`, by device and inode or by resolved path.
// Inputs that do not exist, "-" and "builtin:..." names are skipped.
void refuseToOverwriteInputs(const std::string& output, const std::vector<std::string>& inputs);

// resolveOutput + refuseToOverwriteInputs: what a command checks for each output up front.
OutputTarget checkOutput(const std::string& path, const std::vector<std::string>& inputs = {});

class OutputFile {
public:
    // Resolves and opens the output (the temporary for a Replace target). Throws OutputError.
    explicit OutputFile(const std::string& path);
    // Without commit(): a temporary is unlinked; a direct target keeps what was written.
    ~OutputFile();
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;

    const std::string& path() const { return target_.path; }
    OutputKind kind() const { return target_.kind; }
    // Replace targets are seekable (writeAt); stdout and direct targets only append.
    bool seekable() const { return target_.kind == OutputKind::Replace; }

    void write(const void* data, size_t size);
    void write(std::string_view bytes) { write(bytes.data(), bytes.size()); }
    // Replace targets only: writes at `offset` (OpenEXR seeks back to its chunk table).
    void writeAt(uint64_t offset, const void* data, size_t size);
    // fsync, rename into place, fsync the folder (Replace); flush (stdout). Throws OutputError.
    void commit();
    // Removes the temporary now (a failed encoder); a no-op after commit().
    void discard();

    // Throws OutputError "PATH: cannot write: CAUSE" (the path escaped to one printable line).
    [[noreturn]] void fail(const std::string& cause) const;

private:
    OutputTarget target_;
    int fd_ = -1;
    int dirFd_ = -1;
    std::string tempName_;  // in target_.folder
    int slot_ = -1;         // signal-cleanup table entry
    uint64_t appendPos_ = 0;
    bool committed_ = false;
};

// One call: the whole contents. Throws OutputError.
void writeOutputFile(const std::string& path, const void* data, size_t size);
inline void writeOutputFile(const std::string& path, std::string_view bytes) {
    writeOutputFile(path, bytes.data(), bytes.size());
}

// The temporary-name prefix (tests look for leftovers with it).
constexpr const char* kOutputTempPrefix = ".envlight-";

}  // namespace envlight
