// `envlight bench refit MAP...`: the intensity refit (core/lights/refit.h) measured. For each
// map x method x N: the judged irradiance error (irradiance.h: rel-RMS of luminance over its own
// Fibonacci normals, not the fit's) before and after, the worst channel's rel-RMS, the energy
// change, and the refit's time against the SAT's. A markdown table on stdout (docs/benchmarks.md
// shows it, written by tools/make_benchmarks_page.py from --json).
#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <map>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/lightset.h"
#include "core/io/output_file.h"
#include "core/lights/irradiance.h"

namespace envlight::app {

namespace {

struct RefitBenchOptions {
    std::vector<std::string> maps{"builtin:sky"};
    std::vector<int> counts{4, 16, 64, 256, 1024};
    std::vector<std::string> methods{"median", "variance"};
    int normals = 4096;
    std::string json;
};

double worstChannel(const IrradianceError& e) { return std::max({e.relRmsRgb[0], e.relRmsRgb[1], e.relRmsRgb[2]}); }

int runRefitBench(const RefitBenchOptions& o, GlobalOptions& g) {
    for (int n : o.counts)
        if (n < 1 || n > kMaxRefitLights)
            throw std::invalid_argument("--counts: light counts must be in 1.." + std::to_string(kMaxRefitLights) +
                                        " (above it no set is refit)");
    const Weighting weighting = parseWeighting(g.weighting);
    nlohmann::json rows = nlohmann::json::array();
    // Worst judged rel-RMS over the maps, per method and N, before and after.
    std::map<std::pair<std::string, int>, std::pair<double, double>> worst;
    std::printf("| map | method | N | rel-RMS none | rel-RMS refit | worst channel none | worst channel refit | "
                "energy | scales | refit ms (setup + solve) | SAT ms |\n");
    std::printf("|---|---|---:|---:|---:|---:|---:|---:|---|---:|---:|\n");
    for (const std::string& path : o.maps) {
        LoadedMap lm = loadMapArg(path, g);
        LightGenerator gen(lm.map, weighting, *cliTableBuilder(g));
        IrradianceOptions io;
        io.normals = o.normals;
        io.weighting = weighting;
        const IrradianceReference judge(lm.map, io);
        bool first = true;
        for (const std::string& m : o.methods) {
            for (int n : o.counts) {
                LightSetOptions lo;
                lo.method = *parseMethod(m);
                lo.count = n;
                lo.refit = Refit::Irradiance;
                const LightSet ls = gen.generate(lo);
                for (const std::string& w : ls.warnings) std::fprintf(stderr, "envlight: %s: %s\n", printable(path).c_str(), w.c_str());
                const IrradianceError before = judge.evaluate(ls.unrefit), after = judge.evaluate(ls.lights);
                const RefitStats& st = ls.refitStats;
                // The first refit of a map also pays for the map's irradiance at the fit normals.
                const double setup = first ? ls.refitMs - st.solveMs : 0.0;
                first = false;
                std::printf("| %s | %s | %d | %.3f%% | %.3f%% | %.3f%% | %.3f%% | %+.3f%% | %.3f..%.3f | %.0f + %.1f | %.0f |\n",
                            lm.map.source.c_str(), m.c_str(), ls.partition.produced(), 100 * before.relRms,
                            100 * after.relRms, 100 * worstChannel(before), 100 * worstChannel(after),
                            100 * st.energyChange, st.minScale, st.maxScale, setup, st.solveMs, gen.satMs());
                std::fflush(stdout);
                auto& w = worst[{m, n}];
                w.first = std::max(w.first, before.relRms);
                w.second = std::max(w.second, after.relRms);
                rows.push_back({{"map", lm.map.source}, {"method", m}, {"lights", ls.partition.produced()},
                                {"relrms_none", before.relRms}, {"relrms_refit", after.relRms},
                                {"worst_channel_none", worstChannel(before)}, {"worst_channel_refit", worstChannel(after)},
                                {"energy_change", st.energyChange}, {"min_scale", st.minScale},
                                {"max_scale", st.maxScale}, {"zeroed", st.zeroed}, {"setup_ms", setup},
                                {"solve_ms", st.solveMs}, {"sat_ms", gen.satMs()}, {"converged", st.converged}});
            }
        }
    }
    std::printf("\nworst irradiance rel-RMS over the %zu maps:\n\n| method | N | none | refit |\n|---|---:|---:|---:|\n",
                o.maps.size());
    for (const auto& [key, w] : worst)
        std::printf("| %s | %d | %.3f%% | %.3f%% |\n", key.first.c_str(), key.second, 100 * w.first, 100 * w.second);
    if (!o.json.empty()) writeJsonReport(o.json, rows.dump(2) + "\n");
    return kOk;
}

}  // namespace

void addBenchRefitCommand(CLI::App& app, GlobalOptions& g, int& exitCode) {
    CLI::App* bench = app.get_subcommand("bench");  // addBenchCommand created it
    auto* cmd = bench->add_subcommand(
        "refit", "The intensity refit: judged irradiance error before/after, energy change, time (maps x method x N)");
    addMapLayoutOptions(cmd, g);
    static RefitBenchOptions o;
    cmd->add_option("maps", o.maps, "Map files or builtin:sky[:WxH]")->capture_default_str();
    cmd->add_option("--counts", o.counts, "Light counts")->delimiter(',')->capture_default_str();
    cmd->add_option("--methods", o.methods, "median, variance")
        ->delimiter(',')
        ->check(CLI::IsMember({"median", "variance"}))
        ->capture_default_str();
    cmd->add_option("--normals", o.normals, "Judging normals (irradiance.h)")->check(CLI::Range(16, 1 << 20))->capture_default_str();
    cmd->add_option("--json", o.json, "Also write the rows as JSON here ('-' for stdout)");
    cmd->callback([&g, &exitCode] { exitCode = runRefitBench(o, g); });
}

}  // namespace envlight::app
