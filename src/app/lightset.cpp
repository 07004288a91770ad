#include "app/lightset.h"

#include <CLI/CLI.hpp>

#include <stdexcept>

#include "gpu/lights/gpu_tables.h"

namespace envlight::app {

std::unique_ptr<TableBuilder> cliTableBuilder(const GlobalOptions& g) {
    const std::string why = cpuPathReason(g);
    if (!why.empty()) return std::make_unique<CpuTableBuilder>(why);
    return std::make_unique<gpu::GpuTableBuilder>(context(g), satBuilder(g));
}

LightSetOptions LightSetArgs::options() const {
    // The CLI's IsMember checks have run: these parse.
    LightSetOptions o;
    o.method = *parseMethod(method);
    o.split = *parseSplit(split);
    o.refit = *parseRefit(refit);
    o.centroid = *parseCentroid(centroid);
    o.count = count;
    if (const std::string why = lightSetProblem(o); !why.empty()) throw std::invalid_argument("--count: " + why);
    return o;
}

void addLightSetOptions(CLI::App* cmd, LightSetArgs& a, bool withCount, bool withCentroid) {
    cmd->add_option("--method", a.method, "median (Debevec 2005) or variance (Viriyothai & Debevec 2009)")
        ->check(CLI::IsMember({"median", "variance"}))
        ->capture_default_str();
    cmd->add_option("--split", a.split, "greedy (any count, nested sets) or dfs (2^k, the papers' recursion)")
        ->check(CLI::IsMember({"dfs", "greedy"}))
        ->capture_default_str();
    cmd->add_option("--refit", a.refit, kRefitHelp)->check(CLI::IsMember({"none", "irradiance"}))->capture_default_str();
    if (withCount)
        cmd->add_option("--count,-n", a.count,
                        "Number of lights (dfs: a power of two; more than the map yields: as many as it yields)")
            ->capture_default_str();
    if (withCentroid)
        cmd->add_option("--centroid", a.centroid, "sphere (energy-weighted mean direction) or thetaphi (the report's)")
            ->check(CLI::IsMember({"sphere", "thetaphi"}))
            ->capture_default_str();
}

}  // namespace envlight::app
