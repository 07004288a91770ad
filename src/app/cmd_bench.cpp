// `envlight bench sat`: SAT construction, GPU vs CPU, against a copy-shader and a memcpy floor;
// `envlight bench lights`: light generation after the SAT and end to end, GPU and CPU paths
// (`bench render` is cmd_bench_render.cpp, `bench irradiance` cmd_bench_irradiance.cpp).
// Times are minima over --repeat runs (the least disturbed run on a shared machine); ratios are
// computed within one run of the command.
#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <filesystem>
#include <sstream>

#include <stdlib.h>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/lightset.h"
#include "core/io/envmap_io.h"
#include "core/io/output_file.h"
#include "core/sky.h"
#include "core/timing.h"
#include "gpu/lights/sat_gpu.h"
#include "gpu/vk/vk_check.h"

namespace envlight::app {

namespace {

struct SatBenchOptions {
    std::vector<std::string> sizes{"1024x512", "2048x1024", "4096x2048", "8192x4096"};
    int repeat = 3;
    std::string channels = "all";
    std::string json = "bench_sat.json";
    bool skipReference = false;
};

std::pair<int, int> parseSize(const std::string& s) {
    int W = 0, H = 0;
    if (!scanSize(s, W, H))
        throw std::invalid_argument("--sizes: '" + s + "' is not WxH");
    return {W, H};
}

// 1-minute load average of the machine (the benchmarks run on shared machines), -1 if unknown.
double loadAverage() {
    double l[1];
    return getloadavg(l, 1) == 1 ? l[0] : -1.0;
}

template <class F>
double minTime(int repeat, F&& f) {
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < repeat; ++i) best = std::min(best, f());
    return best;
}

// The GPU kernels against their CPU reference: the largest |a - b| of a box sum over random
// boxes and every channel, in units of b's rounding-error bound (SummedAreaTable::
// boxSumErrorBound, derived in sat.h): at most 2 when both tables keep that bound.
constexpr int kPrecisionBoxes = 4096;
double boxSumErrorRatio(const SummedAreaTable& a, const SummedAreaTable& b) {
    std::mt19937 rng(1);
    double worst = 0;
    for (int c = 0; c < SAT_CHANNEL_COUNT; ++c) {
        if (!b.has(c)) continue;
        const double bound = b.boxSumErrorBound(c);
        for (int k = 0; k < kPrecisionBoxes; ++k) {
            std::uniform_int_distribution<int> x(0, b.width()), y(0, b.height());
            int x0 = x(rng), x1 = x(rng), y0 = y(rng), y1 = y(rng);
            if (x0 > x1) std::swap(x0, x1);
            if (y0 > y1) std::swap(y0, y1);
            const Box box{x0, y0, x1, y1};
            const double e = std::abs(a.boxSum(c, box) - b.boxSum(c, box));
            worst = std::max(worst, bound > 0 ? e / bound : (e > 0 ? INFINITY : 0.0));
        }
    }
    return worst;
}

int runSatBench(const SatBenchOptions& o, GlobalOptions& g) {
    const ChannelMask mask = o.channels == "cut" ? kCutChannels : kAllChannels;
    const int nch = std::popcount(mask);
    checkOutputs({o.json}, {});
    gpu::Context& ctx = context(g);
    const std::string why = gpu::GpuSatBuilder::unsupportedReason(ctx);
    if (!why.empty()) throw gpu::VulkanUnavailable(why);
    for (const std::string& s : o.sizes) (void)parseSize(s);  // every size checked before any output
    gpu::GpuSatBuilder& builder = satBuilder(g);
    nlohmann::json out;
    out["device"] = ctx.info.name;
    out["device_type"] = ctx.info.typeName();
    out["channels"] = nch;
    out["repeat"] = o.repeat;
    out["note"] = "milliseconds, minimum over repeats; bytes = map read once + each channel written once; "
                  "gpu_kernel_ms and copy_shader_ms alternate on the same buffers, gpu_wall_ms is a whole build";
    std::printf("SAT benchmark on %s (%s), %d double channels, min of %d runs\n", ctx.info.name.c_str(),
                ctx.info.typeName(), nch, o.repeat);
    std::printf("%-10s %9s %9s %9s %9s %9s %9s %9s %5s | %8s %8s %8s\n", "size", "gpu_kern", "gpu_wall", "copy_shd",
                "cpu_ref", "cpu_fast", "memcpy", "MB", "load", "kern/cpy", "fast/kern", "ref/fast");
    for (const std::string& s : o.sizes) {
        const auto [W, H] = parseSize(s);
        const EnvMap m = makeDefaultSky(W, H);
        // The ratio: scan passes and copy shader alternate on the same buffers (see
        // compareWithCopyFloor). The wall time is that of a whole build() (upload, fresh
        // allocations, readback), whose own kernel time also pays first-touch page faults.
        const gpu::GpuSatVsCopy vs = builder.compareWithCopyFloor(m, mask, o.repeat);
        gpu::GpuSatTiming best;
        best.kernelMs = best.wallMs = std::numeric_limits<double>::infinity();
        SummedAreaTable gpuSat;
        for (int i = 0; i < o.repeat; ++i) {
            gpu::GpuSatTiming t;
            gpuSat = builder.build(m, mask, Weighting::Exact, &t);
            best.kernelMs = std::min(best.kernelMs, t.kernelMs);
            best.wallMs = std::min(best.wallMs, t.wallMs);
        }
        const double precision = boxSumErrorRatio(gpuSat, buildSatFast(m, mask));
        const double load = loadAverage();
        const double fastMs = minTime(o.repeat, [&] {
            const auto t0 = Clock::now();
            (void)buildSatFast(m, mask);
            return msSince(t0);
        });
        double refMs = 0;
        if (!o.skipReference)
            refMs = minTime(1, [&] {
                const auto t0 = Clock::now();
                (void)buildSatReference(m, mask);
                return msSince(t0);
            });
        // memcpy floor: the same bytes, map in + tables out, as one host copy of the output size
        // plus one of the input size.
        const size_t outBytes = m.pixelCount() * 8 * size_t(nch), inBytes = m.rgb.size() * sizeof(float);
        std::vector<char> src(outBytes, 1), dst(outBytes);
        const double memcpyMs = minTime(o.repeat, [&] {
            const auto t0 = Clock::now();
            std::memcpy(dst.data(), src.data(), outBytes);
            std::memcpy(src.data(), m.rgb.data(), inBytes);
            return msSince(t0);
        });
        const double mb = double(outBytes + inBytes) / 1e6;
        std::printf("%-10s %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f %9.1f %5.2f | %8.2f %8.2f %8.2f\n", s.c_str(),
                    vs.satKernelMs, best.wallMs, vs.copyMs, refMs, fastMs, memcpyMs, mb, load,
                    vs.satKernelMs / vs.copyMs, fastMs / vs.satKernelMs, refMs > 0 ? refMs / fastMs : 0.0);
        std::printf("%-10s passes: %s\n", "", gpu::formatSatPasses(vs.passMs).c_str());
        std::printf("%-10s precision: max |GPU - CPU double| box sum = %.3g of the derived error bound "
                    "(%d random boxes, every channel)\n",
                    "", precision, kPrecisionBoxes);
        std::fflush(stdout);
        out["results"].push_back({{"size", s},
                                  {"width", W},
                                  {"height", H},
                                  {"bytes", outBytes + inBytes},
                                  {"gpu_kernel_ms", vs.satKernelMs},
                                  {"gpu_kernel_in_build_ms", best.kernelMs},
                                  {"gpu_wall_ms", best.wallMs},
                                  {"gpu_error_over_bound", precision},
                                  {"gpu_channel_groups", vs.groups},
                                  {"copy_shader_ms", vs.copyMs},
                                  {"gpu_pass_ms", std::vector<double>(std::begin(vs.passMs), std::end(vs.passMs))},
                                  {"load_average_1min", load},
                                  {"cpu_reference_ms", refMs},
                                  {"cpu_fast_ms", fastMs},
                                  {"memcpy_ms", memcpyMs},
                                  {"ratio_sat_over_copy_shader", vs.satKernelMs / vs.copyMs},
                                  {"ratio_cpu_fast_over_gpu_kernel", fastMs / vs.satKernelMs},
                                  {"ratio_gpu_wall_over_cpu_fast", best.wallMs / fastMs}});
    }
    if (!o.json.empty()) writeJsonReport(o.json, out.dump(2) + "\n");
    return kOk;
}
struct LightsBenchOptions {
    std::vector<std::string> sizes{"1024x512", "2048x1024", "4096x2048", "8192x4096"};
    std::vector<int> counts{16, 64, 256, 1024};
    std::string split = splitName(LightSetOptions{}.split);
    std::string json = "bench_lights.json";
    int repeat = 3;
};

// Light generation after the SAT, and end to end from a file, for both methods on the GPU
// path (GPU SAT + GPU cut evaluation where the cut tables fit) and the CPU path.
int runLightsBench(const LightsBenchOptions& o, GlobalOptions& g) {
    checkOutputs({o.json}, {});
    nlohmann::json out;
    const Split split = *parseSplit(o.split);
    std::printf("light-set benchmark, %s split, min of %d runs; ms\n", splitName(split), o.repeat);
    std::printf("%-10s %-4s %-9s %5s %9s %9s %9s %9s %9s | %s\n", "size", "path", "method", "N", "load", "sat",
                "cuts", "lights", "end2end", "cuts/sat");
    if (!g.cpu) {
        // Compile the GPU pipelines before anything is timed (their first use compiles them, which
        // on lavapipe takes longer than the work).
        const EnvMap warm = makeDefaultSky(64, 32);
        LightGenerator gen(warm, Weighting::Exact, *cliTableBuilder(g));
        LightSetOptions warmUp;
        warmUp.refit = Refit::None;  // the cut and light kernels are what is timed
        (void)gen.generate(warmUp);
    }
    // A private folder (mkdtemp: a new, unpredictable name) for the maps this benchmark loads.
    std::string tmpTemplate = (std::filesystem::temp_directory_path() / "envlight-bench-XXXXXX").string();
    if (!::mkdtemp(tmpTemplate.data())) throw OutputError(tmpTemplate + ": cannot create a temporary folder");
    const std::filesystem::path tmpDir = tmpTemplate;
    struct RemoveOnExit {
        std::filesystem::path p;
        ~RemoveOnExit() {
            std::error_code ec;
            std::filesystem::remove_all(p, ec);
        }
    } removeTmp{tmpDir};
    for (const std::string& s : o.sizes) {
        const auto [W, H] = parseSize(s);
        const std::string file = (tmpDir / ("sky_" + s + ".exr")).string();
        writeExr(file, makeDefaultSky(W, H));
        // The GPU cut search against its CPU reference: the CPU run's leaves that the GPU run made
        // too (a float tie between two candidate cuts can send them apart).
        std::map<std::pair<Method, int>, std::vector<Box>> gpuLeaves;
        for (const bool cpu : {false, true}) {
            if (g.cpu && !cpu) continue;
            GlobalOptions gg = g;
            gg.cpu = cpu;
            const auto t0 = Clock::now();
            LoadedMap lm = loadEnvMap(file);
            const double loadMs = msSince(t0);
            LightGenerator gen(lm.map, Weighting::Exact, *cliTableBuilder(gg));
            const char* path = cpu ? "cpu" : "gpu";
            for (Method method : {Method::MedianCut, Method::Variance})
                for (int n : o.counts) {
                    if (split == Split::Dfs && (n & (n - 1))) continue;
                    LightSetOptions lo;
                    lo.method = method;
                    lo.split = split;
                    lo.count = n;
                    lo.refit = Refit::None;  // timed: the cuts and the lights
                    double cutsMs = 1e300, lightsMs = 1e300;
                    int produced = 0;
                    std::vector<Box> leaves;
                    for (int r = 0; r < o.repeat; ++r) {
                        LightSet ls = gen.generate(lo);
                        cutsMs = std::min(cutsMs, ls.cutsMs);
                        lightsMs = std::min(lightsMs, ls.lightsMs);
                        produced = ls.partition.produced();
                        leaves = std::move(ls.partition.leaves);
                    }
                    std::string agree;
                    int same = -1;
                    if (!cpu && gen.gpuCuts()) gpuLeaves[{method, n}] = leaves;
                    if (const auto it = gpuLeaves.find({method, n}); cpu && it != gpuLeaves.end()) {
                        auto key = [](const Box& b) { return std::array<int, 4>{b.x0, b.y0, b.x1, b.y1}; };
                        std::set<std::array<int, 4>> theirs;
                        for (const Box& b : it->second) theirs.insert(key(b));
                        same = int(std::count_if(leaves.begin(), leaves.end(), [&](const Box& b) { return theirs.count(key(b)) > 0; }));
                        agree = " | leaves as the GPU's: " + std::to_string(same) + "/" + std::to_string(leaves.size());
                    }
                    const double e2e = loadMs + gen.satMs() + cutsMs + lightsMs;
                    std::printf("%-10s %-4s %-9s %5d %9.1f %9.1f %9.2f %9.3f %9.1f | %.3f%s%s\n", s.c_str(), path,
                                methodName(method), n, loadMs, gen.satMs(), cutsMs, lightsMs, e2e,
                                cutsMs / gen.satMs(), gen.gpuCuts() || cpu ? "" : " (cuts on CPU: tables do not fit)",
                                agree.c_str());
                    std::fflush(stdout);
                    out["results"].push_back({{"size", s},
                                              {"path", path},
                                              {"cuts_on", gen.cutsHow()},
                                              {"method", methodName(method)},
                                              {"split", splitName(split)},
                                              {"count", n},
                                              {"produced", produced},
                                              {"load_ms", loadMs},
                                              {"sat_ms", gen.satMs()},
                                              {"cuts_ms", cutsMs},
                                              {"lights_ms", lightsMs},
                                              {"end_to_end_ms", e2e},
                                              {"leaves_same_as_gpu", same >= 0 ? nlohmann::json(same) : nlohmann::json()}});
                }
        }
        std::filesystem::remove(file);
    }
    if (!o.json.empty()) writeJsonReport(o.json, out.dump(2) + "\n");
    return kOk;
}
}  // namespace

void addBenchCommand(CLI::App& app, GlobalOptions& g, int& exitCode) {
    auto* bench = app.add_subcommand("bench", "Benchmarks");
    bench->require_subcommand(1);
    auto* sat = bench->add_subcommand("sat", "SAT construction: GPU kernels vs copy-shader floor vs CPU builds");
    static SatBenchOptions o;
    sat->add_option("--sizes", o.sizes, "Map sizes WxH (procedural sky)")->delimiter(',');
    sat->add_option("--repeat", o.repeat, "Runs per measurement (minimum is reported)")->check(CLI::Range(1, 100));
    sat->add_option("--channels", o.channels, "all (11) or cut (the 5 the cut algorithms read)")
        ->check(CLI::IsMember({"all", "cut"}));
    sat->add_option("--json", o.json, "Write results as JSON here ('' to skip, '-' for stdout)");
    sat->add_flag("--skip-reference", o.skipReference, "Skip the single-threaded reference build");
    sat->callback([&g, &exitCode] { exitCode = runSatBench(o, g); });

    auto* lights = bench->add_subcommand("lights", "Light generation after the SAT and end to end, GPU and CPU paths");
    static LightsBenchOptions lo;
    lights->add_option("--sizes", lo.sizes, "Map sizes WxH (procedural sky written to a temporary EXR)")->delimiter(',');
    lights->add_option("--counts", lo.counts, "Light counts")->delimiter(',');
    lights->add_option("--split", lo.split, "greedy or dfs")->check(CLI::IsMember({"dfs", "greedy"}));
    lights->add_option("--repeat", lo.repeat, "Runs per measurement (minimum is reported)")->check(CLI::Range(1, 100));
    lights->add_option("--json", lo.json, "Write results as JSON here ('' to skip, '-' for stdout)");
    lights->callback([&g, &exitCode] { exitCode = runLightsBench(lo, g); });
}

}  // namespace envlight::app
