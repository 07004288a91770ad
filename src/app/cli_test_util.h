// Test-only: runs the built envlight binary (ENVLIGHT_BINARY) as a user would, through the
// shell, and captures its exit code and output.
#pragma once

#include <sys/wait.h>

#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace envlight::testing {

struct CliRun {
    int code = -1;     // exit status, -1 if it did not exit normally
    std::string out;   // stdout, plus stderr when merged
};

// `env` is prepended (VAR=value ...); stderr is merged into out unless mergeStderr is false
// (then it goes to a file of the test's own, removed after: a test writes no system path, not
// even /dev/null).
inline CliRun runCli(const std::string& args, const std::string& env = "", bool mergeStderr = true) {
    static std::atomic<int> runs{0};
    const std::filesystem::path errFile = std::filesystem::temp_directory_path() /
                                          ("envlight_cli_stderr_" + std::to_string(::getpid()) + "_" + std::to_string(runs++));
    const std::string cmd = env + " " + std::string(ENVLIGHT_BINARY) + " " + args +
                            (mergeStderr ? std::string(" 2>&1") : " 2>'" + errFile.string() + "'");
    CliRun r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
    const int status = pclose(p);
    std::error_code ec;
    std::filesystem::remove(errFile, ec);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

// `envlight ARGS --json FILE` with FILE in a fresh folder `folder` of the temporary directory
// (removed after): the run, and the JSON it wrote (null when it wrote none).
struct BenchRun {
    CliRun run;
    nlohmann::json json;
};
inline BenchRun runBenchJson(const std::string& args, const std::string& folder) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / folder;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const std::filesystem::path json = dir / "bench.json";
    BenchRun b;
    b.run = runCli(args + " --json '" + json.string() + "'");
    if (std::ifstream in(json); in) b.json = nlohmann::json::parse(in, nullptr, false);
    std::filesystem::remove_all(dir);
    return b;
}

inline int lineCount(const std::string& s) {
    int n = 0;
    for (char c : s) n += c == '\n';
    return n;
}

}  // namespace envlight::testing
