// envlight: HDR environment map -> directional lights. Subcommands live in cmd_*.cpp.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include "app/commands.h"
#include "gpu/vk_check.h"

using namespace envlight;
using namespace envlight::app;

int main(int argc, char** argv) {
    CLI::App app{"envlight: turn an HDR environment map into directional lights that reproduce its illumination"};
    app.set_version_flag("--version", "envlight 0.1.0");
    GlobalOptions g;
    app.add_option("--device", g.device, "Vulkan physical device index (see `envlight devices`); env ENVLIGHT_DEVICE")
        ->check(CLI::NonNegativeNumber);
    app.add_flag("--validation", g.validation, "Enable the Vulkan validation layer (env ENVLIGHT_VALIDATION=1)");
    app.add_flag("--clamp-inf", g.clampInf, "Clamp +Inf pixels to the largest finite value instead of failing");
    auto* cpuFlag = app.add_flag("--cpu", g.cpu, "Build SATs and evaluate cuts on the CPU (no Vulkan needed for `lights`)");
    app.add_flag("--gpu", g.gpu, "Build SATs and evaluate cuts on the GPU even when the device is a CPU (lavapipe)")
        ->excludes(cpuFlag);
    app.add_option("--weighting", g.weighting, "Pixel solid angle: exact (default) or report (sin theta)")
        ->check(CLI::IsMember({"exact", "report"}));
    int exitCode = kOk;
    addInfoCommand(app, g, exitCode);
    addDevicesCommand(app, g, exitCode);
    addBenchCommand(app, g, exitCode);
    addCompareCommand(app, g, exitCode);
    addReferenceCommand(app, g, exitCode);
    addBenchRenderCommand(app, g, exitCode);
    addBenchRefitCommand(app, g, exitCode);
    addBenchIrradianceCommand(app, g, exitCode);
    addLightsCommand(app, g, exitCode);
    addRenderCommand(app, g, exitCode);
    addViewCommand(app, g, exitCode);
    app.footer(
        "With no subcommand, runs the main job on the built-in sky.\n"
        "Exit codes: 0 ok, 1 bad input or output, 2 usage, 3 no Vulkan, 4 Vulkan error, 5 internal error.");
    try {
        app.parse(argc, argv);
        if (app.get_subcommands().empty()) exitCode = runMainJob(g);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? kOk : kUsage;
    } catch (const gpu::VulkanUnavailable& e) {
        std::fprintf(stderr, "envlight: %s\n", e.what());
        return kNoVulkan;
    } catch (const gpu::VulkanError& e) {
        std::fprintf(stderr, "envlight: Vulkan error: %s\n", e.what());
        return kVulkanError;
    } catch (const InputError& e) {
        std::fprintf(stderr, "envlight: %s\n", e.what());
        return kInputError;
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "envlight: %s\n", e.what());
        return kUsage;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "envlight: out of host memory\n");
        return kInputError;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "envlight: internal error: %s\n", e.what());
        return kInternal;
    }
    return exitCode;
}
