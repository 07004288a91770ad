#include "core/io/output_file.h"

#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <mutex>
#include <random>

#include "core/io/file_read.h"

namespace envlight {

namespace {

[[noreturn]] void failPath(const std::string& path, const std::string& cause) {
    throw OutputError(printable(path) + ": cannot write: " + printable(cause));
}

std::string errnoText(int err) { return std::strerror(err); }

// ---------------------------------------------------------------------------------------------
// Signal cleanup. A fixed table in static storage, so the handler touches nothing but atomics,
// char arrays and unlink(2), all async-signal-safe. A slot is 0 (free), 1 (being filled or
// emptied) or 2 (holds a temporary to remove).

constexpr int kSlots = 64;
struct Slot {
    std::atomic<int> state{0};
    char path[PATH_MAX + 32];
};
Slot gSlots[kSlots];

extern "C" void removeTemporariesAndReraise(int sig) {
    const int savedErrno = errno;
    for (Slot& s : gSlots)
        if (s.state.load() == 2) ::unlink(s.path);
    // The default action for the conventional exit status (128 + sig for a shell). The signal is
    // blocked while we run, so it is delivered when the handler returns.
    ::signal(sig, SIG_DFL);
    ::raise(sig);
    errno = savedErrno;
}

const int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP};

void installHandlers() {
    static std::once_flag once;
    std::call_once(once, [] {
        for (int sig : kCleanupSignals) {
            struct sigaction old {};
            if (::sigaction(sig, nullptr, &old) != 0) continue;
            // An ignored signal stays ignored (nohup); a handler someone else installed is theirs.
            if ((old.sa_flags & SA_SIGINFO) || old.sa_handler != SIG_DFL) continue;
            struct sigaction sa {};
            sa.sa_handler = removeTemporariesAndReraise;
            sigemptyset(&sa.sa_mask);
            for (int s : kCleanupSignals) sigaddset(&sa.sa_mask, s);
            sa.sa_flags = 0;
            ::sigaction(sig, &sa, nullptr);
        }
    });
}

int registerTemporary(const std::string& path) {
    if (path.size() >= sizeof(Slot::path)) return -1;
    for (int i = 0; i < kSlots; ++i) {
        int expected = 0;
        if (gSlots[i].state.compare_exchange_strong(expected, 1)) {
            std::memcpy(gSlots[i].path, path.c_str(), path.size() + 1);
            gSlots[i].state.store(2);
            return i;
        }
    }
    return -1;  // 64 outputs open at once: the file is still written safely, just not cleaned on a signal
}

void unregisterTemporary(int slot) {
    if (slot < 0) return;
    gSlots[slot].state.store(1);
    gSlots[slot].path[0] = '\0';
    gSlots[slot].state.store(0);
}

// 12 characters from 62: 71 random bits, from the kernel's generator.
std::string randomSuffix() {
    static const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
    unsigned char bytes[12];
    if (::getrandom(bytes, sizeof bytes, 0) != ssize_t(sizeof bytes)) {
        std::random_device rd;
        for (unsigned char& b : bytes) b = static_cast<unsigned char>(rd());
    }
    std::string s;
    for (unsigned char b : bytes) s += kAlphabet[b % 62];
    return s;
}

std::string parentOf(const std::string& p) {
    const size_t slash = p.find_last_of('/');
    if (slash == std::string::npos) return ".";
    if (slash == 0) return "/";
    return p.substr(0, slash);
}

std::string nameOf(const std::string& p) {
    const size_t slash = p.find_last_of('/');
    return slash == std::string::npos ? p : p.substr(slash + 1);
}

std::string canonical(const std::string& p, int& err) {
    char buf[PATH_MAX];
    if (!::realpath(p.c_str(), buf)) {
        err = errno;
        return "";
    }
    err = 0;
    return buf;
}

std::string join(const std::string& folder, const std::string& name) {
    return folder == "/" ? "/" + name : folder + "/" + name;
}

void writeAll(int fd, const void* data, size_t size, const OutputFile& out) {
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t w = ::write(fd, p, size);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) out.fail(w < 0 ? errnoText(errno) : "short write");
        p += w;
        size -= size_t(w);
    }
}

}  // namespace

OutputTarget resolveOutput(const std::string& path) {
    OutputTarget t;
    t.path = path;
    if (path == "-") {
        t.kind = OutputKind::Stdout;
        return t;
    }
    if (path.empty()) throw OutputError("an output path is empty");
    // A device or FIFO, however it is reached, is written in place. This also covers the
    // kernel's "magic" links such as /dev/stdout -> /proc/self/fd/1 -> pipe:[N], which stat()
    // follows but whose link text names no path.
    struct stat direct {};
    if (::stat(path.c_str(), &direct) == 0 && (S_ISCHR(direct.st_mode) || S_ISFIFO(direct.st_mode))) {
        t.kind = OutputKind::Direct;
        int err = 0;
        t.resolved = canonical(path, err);
        if (err) t.resolved = path;
        return t;
    }
    // Follow symlinks ourselves, so that a dangling one leads to the file it will create.
    std::string p = path;
    struct stat st {};
    bool exists = false;
    for (int hops = 0;; ++hops) {
        if (hops > 40) failPath(path, "too many levels of symbolic links");
        if (::lstat(p.c_str(), &st) != 0) {
            if (errno != ENOENT) failPath(path, errnoText(errno));
            break;
        }
        if (!S_ISLNK(st.st_mode)) {
            exists = true;
            break;
        }
        char link[PATH_MAX];
        const ssize_t n = ::readlink(p.c_str(), link, sizeof link - 1);
        if (n < 0) failPath(path, "cannot read the symbolic link " + p + " (" + errnoText(errno) + ")");
        link[n] = '\0';
        p = link[0] == '/' ? std::string(link) : join(parentOf(p), link);
    }
    if (exists && S_ISDIR(st.st_mode)) failPath(path, "is a folder, not a file");
    const std::string name = nameOf(p);
    if (name.empty() || name == "." || name == "..") failPath(path, "names a folder, not a file");
    if (name.size() > NAME_MAX) failPath(path, "the file name is longer than " + std::to_string(NAME_MAX) + " bytes");
    int err = 0;
    const std::string folder = canonical(parentOf(p), err);
    if (err == ENOENT) failPath(path, "the folder " + parentOf(p) + " does not exist");
    if (err == ENOTDIR) failPath(path, parentOf(p) + " is not a folder");
    if (err) failPath(path, "the folder " + parentOf(p) + ": " + errnoText(err));
    t.folder = folder;
    t.name = name;
    t.resolved = join(folder, name);
    if (!exists || S_ISREG(st.st_mode)) {
        t.kind = OutputKind::Replace;
        if (::access(folder.c_str(), W_OK) != 0)
            failPath(path, "the folder " + folder + " is not writable (" + errnoText(errno) + ")");
    } else if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
        t.kind = OutputKind::Direct;
    } else {
        failPath(path, std::string("is a ") + (S_ISBLK(st.st_mode) ? "block device" : "socket") +
                           "; envlight writes only regular files, character devices and FIFOs");
    }
    return t;
}

void refuseToOverwriteInputs(const std::string& output, const std::vector<std::string>& inputs) {
    const OutputTarget t = resolveOutput(output);
    if (t.kind == OutputKind::Stdout) return;
    struct stat os {};
    const bool outExists = ::stat(t.resolved.c_str(), &os) == 0;
    for (const std::string& in : inputs) {
        if (in.empty() || in == "-" || in.rfind("builtin:", 0) == 0) continue;
        struct stat is {};
        const bool sameInode = outExists && ::stat(in.c_str(), &is) == 0 && is.st_dev == os.st_dev && is.st_ino == os.st_ino;
        int err = 0;
        const std::string inResolved = canonical(in, err);
        if (sameInode || (!err && inResolved == t.resolved))
            throw OutputError(printable(output) + ": is the input " + printable(in) + "; refusing to overwrite an input");
    }
}

OutputTarget checkOutput(const std::string& path, const std::vector<std::string>& inputs) {
    OutputTarget t = resolveOutput(path);
    if (!inputs.empty()) refuseToOverwriteInputs(path, inputs);
    return t;
}

OutputFile::OutputFile(const std::string& path) {
    target_ = resolveOutput(path);
    if (target_.kind == OutputKind::Stdout) {
        // What was printed through stdio or iostreams comes first.
        std::fflush(stdout);
        std::cout.flush();
        fd_ = STDOUT_FILENO;
        return;
    }
    if (target_.kind == OutputKind::Direct) {
        fd_ = ::open(target_.resolved.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
        if (fd_ < 0) fail(errnoText(errno));
        struct stat st {};
        if (::fstat(fd_, &st) != 0 || !(S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode))) {
            ::close(fd_);
            fd_ = -1;
            fail("changed while it was being opened");
        }
        return;
    }
    dirFd_ = ::open(target_.folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dirFd_ < 0) fail("cannot open the folder " + target_.folder + " (" + errnoText(errno) + ")");
    struct stat old {};
    const bool replacing = ::fstatat(dirFd_, target_.name.c_str(), &old, 0) == 0 && S_ISREG(old.st_mode);
    int err = EEXIST;
    {
        installHandlers();
        // Registered before it is created: the block covers only this thread, and a signal for
        // the process may run the handler on any other (a renderer's, OpenEXR's). A handler
        // that runs before the file exists unlinks nothing; if the name was taken (EEXIST, which
        // 71 random bits make a planted file's chance, not a collision's) the entry goes again
        // before anything else can happen in this thread.
        for (int attempt = 0; attempt < 32 && fd_ < 0 && err == EEXIST; ++attempt) {
            tempName_ = std::string(kOutputTempPrefix) + randomSuffix();
            slot_ = registerTemporary(join(target_.folder, tempName_));
            fd_ = ::openat(dirFd_, tempName_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
            err = fd_ < 0 ? errno : 0;
            if (fd_ < 0) {
                unregisterTemporary(slot_);
                slot_ = -1;
            }
        }
    }
    if (fd_ < 0) {
        ::close(dirFd_);
        dirFd_ = -1;
        fail("cannot create a temporary file in " + target_.folder + " (" + errnoText(err) + ")");
    }
    if (replacing) {
        // The replaced file's owner (when we may set it) and mode, as cp and editors keep them.
        // Best effort: a file we may not chown keeps our ownership, as with cp.
        if (::geteuid() == 0) (void)!::fchown(fd_, old.st_uid, old.st_gid);
        (void)!::fchmod(fd_, old.st_mode & 07777);
    }
}

OutputFile::~OutputFile() {
    if (!committed_) discard();
    if (fd_ >= 0 && fd_ != STDOUT_FILENO) ::close(fd_);
    if (dirFd_ >= 0) ::close(dirFd_);
}

void OutputFile::fail(const std::string& cause) const { failPath(target_.path, cause); }

void OutputFile::write(const void* data, size_t size) {
    if (committed_ || fd_ < 0) fail("written after it was closed");
    if (target_.kind == OutputKind::Replace) {
        writeAt(appendPos_, data, size);
        return;
    }
    writeAll(fd_, data, size, *this);
}

void OutputFile::writeAt(uint64_t offset, const void* data, size_t size) {
    if (!seekable()) fail("cannot seek in a device, FIFO or standard output");
    if (committed_ || fd_ < 0) fail("written after it was closed");
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t w = ::pwrite(fd_, p, size, off_t(offset));
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) fail(w < 0 ? errnoText(errno) : "short write");
        p += w;
        size -= size_t(w);
        offset += uint64_t(w);
    }
    appendPos_ = std::max(appendPos_, offset);
}

void OutputFile::commit() {
    if (committed_) return;
    if (fd_ < 0) fail("closed before it was complete");
    if (target_.kind == OutputKind::Stdout) {
        committed_ = true;
        return;
    }
    if (target_.kind == OutputKind::Direct) {
        const int fd = fd_;
        fd_ = -1;
        committed_ = true;
        if (::close(fd) != 0) fail(errnoText(errno));
        return;
    }
    if (::fsync(fd_) != 0) fail("fsync: " + errnoText(errno));
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("close: " + errnoText(errno));
    if (::renameat(dirFd_, tempName_.c_str(), dirFd_, target_.name.c_str()) != 0)
        fail("cannot rename the temporary file into place (" + errnoText(errno) + ")");
    committed_ = true;
    unregisterTemporary(slot_);
    slot_ = -1;
    // The rename itself is durable once the folder is; some file systems cannot fsync a folder.
    if (::fsync(dirFd_) != 0 && errno != EINVAL && errno != EROFS) fail("fsync of the folder: " + errnoText(errno));
}

void OutputFile::discard() {
    if (committed_) return;
    if (target_.kind == OutputKind::Replace && !tempName_.empty() && dirFd_ >= 0) {
        ::unlinkat(dirFd_, tempName_.c_str(), 0);
        unregisterTemporary(slot_);
        slot_ = -1;
        tempName_.clear();
    }
}

void writeOutputFile(const std::string& path, const void* data, size_t size) {
    OutputFile out(path);
    out.write(data, size);
    out.commit();
}

}  // namespace envlight
