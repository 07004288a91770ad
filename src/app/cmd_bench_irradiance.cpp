// `envlight bench irradiance [MAP...]`: the light-set quality table. For each map, each split
// (dfs, greedy), each method (median cut, variance) and each count N, the diffuse irradiance
// error of the N lights against the full map (IrradianceReference: relative RMS and max over
// --normals directions, core/lights/irradiance.h). Everything runs on the CPU in double (the
// threaded SAT, the CPU cut search), so the numbers are the same on every machine and every
// run; only the reference build time in the heading is a measurement.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "app/cli_util.h"
#include "app/commands.h"
#include "core/lights/irradiance.h"
#include "core/lights/light_set.h"

namespace envlight::app {

namespace {

struct IrradianceBenchOptions {
    std::vector<std::string> maps{"builtin:sky:1024x512"};
    std::vector<int> counts{16, 64, 256};
    int normals = 4096;
};

int runIrradianceBench(const IrradianceBenchOptions& o, GlobalOptions& g) {
    for (int n : o.counts)
        if (n < 1) throw std::invalid_argument("--counts: " + std::to_string(n) + " is not a light count (>= 1)");
    const Weighting weighting = parseWeighting(g.weighting);
    for (const std::string& arg : o.maps) {
        const LoadedMap lm = loadMapArg(arg, g);
        const auto t0 = std::chrono::steady_clock::now();
        CpuTableBuilder cpu;  // the CPU's double tables, whatever the device
        LightGenerator gen(lm.map, weighting, cpu);
        IrradianceOptions io;
        io.normals = o.normals;
        io.weighting = weighting;
        const IrradianceReference ref(lm.map, io);
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("%s %dx%d (SAT and reference %.1f s, %d normals): irradiance relative RMS error (max)\n",
                    arg.c_str(), lm.map.width, lm.map.height, secs, int(ref.normals().size()));
        for (Split s : {Split::Dfs, Split::Greedy})
            for (Method m : {Method::MedianCut, Method::Variance}) {
                char buf[96];
                std::snprintf(buf, sizeof buf, "  %-8s %-6s", methodName(m), splitName(s));
                std::string row = buf;
                for (int n : o.counts) {
                    LightSetOptions lo;
                    lo.method = m;
                    lo.split = s;
                    lo.count = n;
                    lo.refit = Refit::None;  // the papers' lights: the methods' own error
                    char cell[64] = "(dfs: not 2^k)";
                    if (lightSetProblem(lo).empty()) {
                        const LightSet ls = gen.generate(lo);
                        const Partition& p = ls.partition;
                        const IrradianceError e = ref.evaluate(ls.lights);
                        std::snprintf(cell, sizeof cell, "%.4f (%.4f)%s", e.relRms, e.maxRel,
                                      p.clamped ? (" " + std::to_string(p.produced()) + " lights").c_str() : "");
                    }
                    std::snprintf(buf, sizeof buf, "  N=%-4d %-26s", n, cell);
                    row += buf;
                }
                row.erase(row.find_last_not_of(' ') + 1);
                std::printf("%s\n", row.c_str());
            }
        std::fflush(stdout);
    }
    return kOk;
}

}  // namespace

void addBenchIrradianceCommand(CLI::App& app, GlobalOptions& g, int& exitCode) {
    static IrradianceBenchOptions o;
    CLI::App* cmd = app.get_subcommand("bench")->add_subcommand(  // addBenchCommand made `bench`
        "irradiance", "Light-set quality: irradiance error against the full map per method, split and N (CPU, reproducible)");
    addMapLayoutOptions(cmd, g);
    cmd->callback([&g, &exitCode] { exitCode = runIrradianceBench(o, g); });
    cmd->add_option("MAP", o.maps, "Environment maps (.exr, .hdr, .pfm, any layout: --projection), or builtin:sky[:WxH]")->capture_default_str();
    cmd->add_option("--counts", o.counts, "Light counts")->delimiter(',')->capture_default_str();
    cmd->add_option("--normals", o.normals, "Normals the error is measured over (spherical Fibonacci)")
        ->check(CLI::Range(16, 1 << 20))
        ->capture_default_str();
}

}  // namespace envlight::app
