#include "core/io/file_read.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>

#include "core/io/envmap_io.h"

namespace envlight {

std::string printable(const std::string& s) {
    std::string out;
    out.reserve(s.size());
    for (const char ch : s) {
        const auto c = static_cast<unsigned char>(ch);
        if (c < 0x20 || c == 0x7f) {
            char hex[8];
            std::snprintf(hex, sizeof hex, "\\x%02x", c);
            out += hex;
        } else {
            out += ch;
        }
    }
    return out;
}

namespace {

[[noreturn]] void fail(const std::string& name, const std::string& cause) {
    throw InputError(printable(name) + ": " + cause);
}

std::string typeName(mode_t mode) {
    if (S_ISFIFO(mode)) return "a FIFO";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    return "not a plain file";
}

struct Fd {
    int fd;
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
};

}  // namespace

std::vector<uint8_t> readRegularFile(const std::string& path, uint64_t maxBytes, const std::string& name,
                                     const char* kind) {
    // stat() first: opening a device can have effects of its own (a tape rewinds, a tty
    // becomes the controlling terminal), so only what is a regular file now gets opened.
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        if (errno == ENOENT || errno == ENOTDIR) fail(name, "no such file");
        fail(name, std::string("cannot access the file (") + std::strerror(errno) + ")");
    }
    if (S_ISDIR(st.st_mode)) fail(name, std::string("is a directory, not ") + kind);
    if (!S_ISREG(st.st_mode)) fail(name, "not a regular file (" + typeName(st.st_mode) + ")");

    Fd f{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK)};
    if (f.fd < 0) fail(name, std::string("cannot open the file (") + std::strerror(errno) + ")");
    if (::fstat(f.fd, &st) != 0) fail(name, std::string("cannot read the file (") + std::strerror(errno) + ")");
    if (!S_ISREG(st.st_mode)) fail(name, "not a regular file (" + typeName(st.st_mode) + ")");
    const uint64_t size = uint64_t(st.st_size);
    if (size == 0) fail(name, "empty file");
    if (size > maxBytes || size >= std::numeric_limits<size_t>::max() / 2)
        fail(name, "file of " + std::to_string(size) + " bytes is larger than the limit of " +
                       std::to_string(maxBytes) + " bytes");

    std::vector<uint8_t> bytes(size_t(size) + 1);  // +1 notices a file that grew meanwhile
    size_t got = 0;
    while (got < bytes.size()) {
        const ssize_t n = ::read(f.fd, bytes.data() + got, bytes.size() - got);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) fail(name, std::string("read error (") + std::strerror(errno) + ")");
        if (n == 0) break;
        got += size_t(n);
    }
    if (got == 0) fail(name, "empty file");
    if (got > size) fail(name, "the file grew while it was read");
    bytes.resize(got);
    return bytes;
}

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

}  // namespace envlight
