// envlight: HDR environment map -> directional lights. Subcommands live in cmd_*.cpp.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/commands.h"
#include "core/io/output_file.h"
#include "gpu/vk/vk_check.h"

namespace {

// One line on stderr: the message with newlines folded (CLI11 messages may hold several).
void printError(const std::string& prefix, std::string msg) {
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    while (!msg.empty() && msg.back() == ' ') msg.pop_back();
    std::fprintf(stderr, "envlight: %s%s\n", prefix.c_str(), msg.c_str());
}

// --device / ENVLIGHT_DEVICE: a decimal index that fits an int. Checked on the text, so that
// "abc", "-1" and 99999999999999 are usage errors that name the value.
std::string deviceIndexProblem(std::string& s) {
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || *end || errno == ERANGE || v > INT_MAX)
        return "'" + s + "' is not a device index (--device N or ENVLIGHT_DEVICE=N, N from 0; see `envlight devices`)";
    return "";
}

}  // namespace

using namespace envlight;
using namespace envlight::app;

// README "Exit codes": what a failure that reached main means, in the order of precedence
// (std::invalid_argument is the CLI's own usage checks; core preconditions throw
// std::logic_error, exit 5).
static int exitCodeOf(const std::exception& e) {
    if (dynamic_cast<const NoDisplay*>(&e)) return kNoDisplay;
    if (dynamic_cast<const gpu::VulkanUnavailable*>(&e)) return kNoVulkan;
    if (dynamic_cast<const gpu::VulkanError*>(&e)) return kVulkanError;
    if (dynamic_cast<const InputError*>(&e) || dynamic_cast<const OutputError*>(&e)) return kInputError;
    if (dynamic_cast<const std::invalid_argument*>(&e)) return kUsage;
    if (dynamic_cast<const std::bad_alloc*>(&e)) return kInputError;
    return kInternal;
}

int main(int argc, char** argv) {
    CLI::App app{"envlight: turn an HDR environment map into directional lights that reproduce its illumination"};
    app.set_version_flag("--version", "envlight 0.1.0");
    GlobalOptions g;
    app.add_option("--device", g.device, "Vulkan physical device index (see `envlight devices`); env ENVLIGHT_DEVICE")
        ->envname("ENVLIGHT_DEVICE")
        ->check(CLI::Validator(deviceIndexProblem, "INDEX", "device index"));
    app.add_flag("--validation", g.validation, "Enable the Vulkan validation layer (env ENVLIGHT_VALIDATION=1)");
    app.add_flag("--clamp-inf", g.clampInf, "Clamp +Inf pixels to the largest finite value instead of failing");
    auto* cpuFlag = app.add_flag("--cpu", g.cpu, "Build SATs and evaluate cuts on the CPU (no Vulkan needed for `lights`)");
    app.add_flag("--gpu", g.gpu, "Build SATs and evaluate cuts on the GPU even when the device is a CPU (lavapipe)")
        ->excludes(cpuFlag);
    app.add_option("--weighting", g.weighting, "Pixel solid angle: exact (default) or report (sin theta)")
        ->check(CLI::IsMember({"exact", "report"}));
    app.add_option("--max-pixels", g.maxPixels,
                   "Refuse maps with more pixels than this, before reading them (default 2^28 = 16384 x 16384)")
        ->check(CLI::Range(int64_t(1), int64_t(1) << 34));
    int exitCode = kOk;
    // In this order in --help.
    for (auto add : {addInfoCommand, addDevicesCommand, addBenchCommand, addCompareCommand, addReferenceCommand,
                     addBenchRenderCommand, addBenchRefitCommand, addBenchIrradianceCommand, addLightsCommand,
                     addRenderCommand, addConvertCommand, addViewCommand})
        add(app, g, exitCode);
    app.footer(
        "With no subcommand, runs the main job on the built-in sky.\n"
        "Exit codes: 0 ok, 1 bad input or output, 2 usage, 3 no Vulkan, 4 Vulkan error, 5 internal error, "
        "6 no display (view).");
    try {
        app.parse(argc, argv);
        if (app.get_subcommands().empty()) exitCode = runMainJob(g);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
        printError("", std::string(e.what()) + " (see envlight --help)");
        return kUsage;
    } catch (const std::exception& e) {
        const int code = exitCodeOf(e);
        if (code == kVulkanError) printError("Vulkan error: ", e.what());
        else if (code == kInternal) printError("internal error: ", e.what());
        else if (dynamic_cast<const std::bad_alloc*>(&e)) printError("", "out of host memory");
        else printError("", e.what());
        return code;
    }
    return exitCode;
}
