// Shared by the subcommands: exit codes, map sources, the Vulkan context.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "core/io/envmap_io.h"
#include "core/layout/probe_io.h"
#include "core/lights/sat.h"
#include "gpu/vk/device.h"

namespace envlight::gpu {
class GpuSatBuilder;
}

namespace envlight::app {

// Exit codes (docs/cli.md "Exit codes").
enum Exit : int {
    kOk = 0,
    kInputError = 1,    // bad input file, unwritable output, bad values
    kUsage = 2,         // command-line error
    kNoVulkan = 3,      // no loader, no driver or no suitable device
    kVulkanError = 4,   // a Vulkan call failed, or device memory ran out
    kInternal = 5,      // a bug: an unexpected exception or a violated precondition (std::logic_error)
    kNoDisplay = 6,     // `view`: no display to open a window on (run it under xvfb-run)
};

// "WxH" with W, H positive integers and nothing after (the callers bound them and word the error).
bool scanSize(const std::string& s, int& w, int& h);

// `view` found no display (no DISPLAY / WAYLAND_DISPLAY, or it cannot be opened): exit 6.
struct NoDisplay : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct GlobalOptions {
    int device = -1;
    bool validation = false;
    bool clampInf = false;
    bool cpu = false;  // --cpu: SATs and cuts on the CPU (no Vulkan needed for `lights`)
    bool gpu = false;  // --gpu: SATs and cuts on the GPU even on a CPU device (lavapipe)
    std::string weighting = "exact";
    int64_t maxPixels = int64_t(1) << 28;  // --max-pixels: maps above are refused unread
    // --projection (empty: detect) and --rotate of the commands that read maps (addMapLayoutOptions).
    std::string projection;
    double rotate = 0;
};

// "builtin:sky" (2048x1024) or "builtin:sky:WxH" gives the embedded procedural sky;
// anything else is a file path. Prints repairs to stderr.
// Where `lights`, `render` and `view` build SATs and evaluate cuts: the GPU, unless --cpu, or
// the device is itself a CPU (lavapipe) and --gpu was not given: there the threaded CPU build
// is several times faster (see `envlight bench sat`). Returns "" for the GPU, else the reason.
std::string cpuPathReason(const GlobalOptions& g);
// The same rule for a context of the caller's own (the viewer's).
std::string cpuPathReason(const GlobalOptions& g, const gpu::Context& ctx);

// The map as a lat-long map, whatever its layout (core/layout/probe_io.h, with --projection and
// --rotate); `probe` says how it was read.
LoadedProbe loadMapArg(const std::string& arg, const GlobalOptions& g);
Weighting parseWeighting(const std::string& s);

// The context is created on first use, once per process (batches reuse it), and so is the
// SAT builder with its compiled pipelines. satBuilder() throws VulkanUnavailable when the
// device cannot build SATs (GpuSatBuilder::unsupportedReason).
gpu::Context& context(const GlobalOptions& g);
bool haveContext();
gpu::GpuSatBuilder& satBuilder(const GlobalOptions& g);

}  // namespace envlight::app
