// `envlight info MAP...` and the main job: load, build the SAT (GPU by default), summarise.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "app/cli_util.h"
#include "app/commands.h"
#include "core/frame.h"
#include "gpu/lights/sat_gpu.h"
#include "core/timing.h"
#include "gpu/vk/vk_check.h"

namespace envlight::app {

namespace {
}  // namespace

void addDevicesCommand(CLI::App& app, GlobalOptions& g, int& exitCode) {
    auto* cmd = app.add_subcommand("devices", "List Vulkan devices and what envlight can do on each");
    cmd->callback([&g, &exitCode] {
        (void)g;
        const auto devs = gpu::listDevices();
        for (const auto& d : devs)
            std::printf("%d: %s (%s, Vulkan %u.%u)\n", d.index, d.name.c_str(), d.typeName(),
                        VK_API_VERSION_MAJOR(d.apiVersion), VK_API_VERSION_MINOR(d.apiVersion));
        exitCode = kOk;
    });
}

void addInfoCommand(CLI::App& app, GlobalOptions& g, int& exitCode) {
    auto* cmd = app.add_subcommand("info", "Load maps, build their summed-area tables, print a summary with timings");
    addMapLayoutOptions(cmd, g);
    static std::vector<std::string> maps;
    cmd->add_option("maps", maps, "Map files (.exr, .hdr, .pfm; six face files by one of their names) or builtin:sky[:WxH]")->required();
    cmd->callback([&g, &exitCode] { exitCode = runInfo(maps, g); });
}

int runInfo(const std::vector<std::string>& maps, GlobalOptions& g) {
    const Weighting weighting = parseWeighting(g.weighting);
    // Vulkan first, so that a machine without it fails before anything is printed.
    if (!g.cpu) context(g);
    for (const std::string& arg : maps) {
        const auto t0 = Clock::now();
        LoadedProbe lm = loadMapArg(arg, g);
        const double loadMs = msSince(t0);
        const EnvMap& m = lm.map;
        std::printf("map        %s\n", printable(m.source).c_str());
        std::printf("format     %s (%.1f ms to load)\n", lm.format.c_str(), loadMs);
        std::printf("layout     %s\n", lm.probe.describe(m.width, m.height).c_str());
        if (lm.repairs.any()) std::printf("repairs    %s\n", lm.repairs.summary().c_str());

        SummedAreaTable sat;
        std::string how;
        bool gpuBuilt = false;
        std::string passes;
        if (!g.cpu) {
            gpu::Context& ctx = context(g);
            const std::string why = gpu::GpuSatBuilder::unsupportedReason(ctx);
            if (why.empty()) {
                gpu::GpuSatBuilder& builder = satBuilder(g);
                gpu::GpuSatTiming t;
                sat = builder.build(m, kAllChannels, weighting, &t);
                char buf[256];
                std::snprintf(buf, sizeof buf, "GPU %s: kernels %.2f ms, wall %.2f ms (upload %.2f, readback %.2f, %d group%s)",
                              ctx.info.name.c_str(), t.kernelMs, t.wallMs, t.uploadMs, t.readbackMs, t.groups,
                              t.groups == 1 ? "" : "s");
                how = buf;
                gpuBuilt = true;
                passes = "passes     " + gpu::formatSatPasses(t.passMs) + "\n";
            } else {
                std::fprintf(stderr, "envlight: %s; building the SAT on the CPU\n", why.c_str());
            }
        }
        const auto tc = Clock::now();
        const SummedAreaTable cpu = buildSatFast(m, kAllChannels, weighting);
        const double cpuMs = msSince(tc);
        if (!gpuBuilt) {
            sat = cpu;
            char buf[128];
            std::snprintf(buf, sizeof buf, "CPU (%s): %.2f ms", "threaded double", cpuMs);
            how = buf;
        }
        std::printf("SAT        %d channels, double, %s\n", SAT_CHANNEL_COUNT, how.c_str());
        std::printf("%s", passes.c_str());
        if (gpuBuilt) std::printf("CPU SAT    threaded double build: %.2f ms\n", cpuMs);
        // Summary from the tables: totals and the whole-map centroid.
        const Box whole{0, 0, m.width, m.height};
        const double E = sat.total(SAT_L);
        std::printf("energy     sum L dOmega = %.6g (luminance x sr); rgb = (%.6g, %.6g, %.6g)\n", E, sat.total(SAT_R),
                    sat.total(SAT_G), sat.total(SAT_B));
        const glm::dvec3 c(sat.total(SAT_LX), sat.total(SAT_LY), sat.total(SAT_LZ));
        const double len = std::sqrt(glm::dot(c, c));
        if (len > 0) {
            double th, ph;
            thetaPhiFromDirection(c, th, ph);
            std::printf("centroid   direction (%.4f, %.4f, %.4f), theta %.2f deg, phi %.2f deg\n", c.x / len, c.y / len,
                        c.z / len, th * 180 / kPi, ph * 180 / kPi);
        }
        const BoxMoments mo = boxMoments(sat, whole);
        std::printf("variance   sum L((phi-phi_c)^2+(theta-theta_c)^2) = %.6g (error bound %.2g)\n", mo.variance,
                    boxVarianceErrorBound(sat, whole));
        if (gpuBuilt) {
            double worst = 0;
            for (int ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
                const double d = std::fabs(sat.total(ch) - cpu.total(ch));
                const double bound = sat.boxSumErrorBound(ch) + cpu.boxSumErrorBound(ch);
                if (bound > 0) worst = std::max(worst, d / bound);
            }
            std::printf("check      GPU vs CPU totals: worst |difference| / error bound = %.3g\n", worst);
            if (worst > 1.0) throw gpu::VulkanError("GPU SAT disagrees with the CPU reference beyond the error bound");
        }
    }
    return kOk;
}

int runMainJob(GlobalOptions& g) {
    const int rc = runInfo({"builtin:sky"}, g);
    return rc == kOk ? runRenderDefaults("builtin:sky", "envlight_default.png", g) : rc;
}

}  // namespace envlight::app
