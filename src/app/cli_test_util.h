// Test-only: runs the built envlight binary (ENVLIGHT_BINARY) as a user would, through the
// shell, and captures its exit code and output.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace envlight::testing {

struct CliRun {
    int code = -1;     // exit status, -1 if it did not exit normally
    std::string out;   // stdout, plus stderr when merged
};

// `env` is prepended (VAR=value ...); stderr is merged into out unless mergeStderr is false.
inline CliRun runCli(const std::string& args, const std::string& env = "", bool mergeStderr = true) {
    const std::string cmd =
        env + " " + std::string(ENVLIGHT_BINARY) + " " + args + (mergeStderr ? " 2>&1" : " 2>/dev/null");
    CliRun r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

inline int lineCount(const std::string& s) {
    int n = 0;
    for (char c : s) n += c == '\n';
    return n;
}

}  // namespace envlight::testing
