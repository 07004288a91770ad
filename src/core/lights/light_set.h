// From a map to a light set: the one pipeline behind the command line (lights, render, bench),
// the viewer and the Python package, and the one place its defaults live.
//
// The tables are built once per map, by the TableBuilder a front end gives (CpuTableBuilder
// here; the GPU's is gpu/lights/gpu_tables.h), and any number of light sets are then made from
// them: partitionMap -> computeLights -> the intensity refit (refit.h).
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/envmap.h"
#include "core/layout/probe_io.h"
#include "core/lights/cuts.h"
#include "core/lights/export.h"
#include "core/lights/lights.h"
#include "core/lights/refit.h"
#include "core/lights/sat.h"

namespace envlight {

// The defaults of every front end (docs/method.md; `--refit` and the count were chosen from
// `envlight bench refit` and `envlight bench render`).
struct LightSetOptions {
    Method method = Method::Variance;
    Split split = Split::Greedy;
    int64_t count = 64;
    Centroid centroid = Centroid::Sphere;
    Refit refit = Refit::Irradiance;
    // Also each light's energy angular radius (light_size.h): USD's `angle`. One pass over the map.
    bool angularRadii = false;
};

// The refit's Gram matrix is N x N doubles and its solve grows faster than N^2: above this many
// lights (128 MiB of matrix) a set keeps the papers' intensities, with a warning.
inline constexpr int kMaxRefitLights = 4096;

// The warnings a partition carries, one line each: the count capped to what the map yields, a
// black map. generate() adds the refit's; the viewer, which keeps partitions, prints these.
std::vector<std::string> partitionWarnings(const Partition& partition);

// The warning of a set of `lights` lights that keeps the papers' intensities for that reason.
std::string refitSkippedWarning(int64_t lights);

// Why `options` cannot be asked for, in one line ("" if they can): a count below 1, or a dfs
// count that is not a power of two. Counts above what a map yields are not a problem: they are
// capped, with a warning.
std::string lightSetProblem(const LightSetOptions& options);

struct LightSet {
    Partition partition;
    std::vector<Light> lights;
    std::vector<double> angularRadii;  // options.angularRadii: one per light
    // One line each, for the user: the count capped to what the map yields, the refit skipped,
    // a black map (every light of zero power).
    std::vector<std::string> warnings;
    bool refitted = false;
    std::vector<Light> unrefit;  // refitted: the papers' lights before the refit
    RefitStats refitStats;
    double cutsMs = 0, lightsMs = 0, refitMs = 0;  // wall; refitMs includes the map's fit setup on first use
};

// A map's tables: the SAT with every channel, and the cut search over it.
struct LightTables {
    SummedAreaTable sat;
    std::unique_ptr<CutEvaluator> cuts;  // null: the CPU's (CpuCutEvaluator over sat)
    double satMs = 0;                    // the table alone, wall (not the cut search's set-up)
    std::string satHow;                  // e.g. "CPU threaded double 12.3 ms (--cpu)"
    std::string cutsHow = "CPU";         // "GPU" or "CPU (why)"
};

class TableBuilder {
public:
    virtual ~TableBuilder() = default;
    virtual LightTables build(const EnvMap& map, Weighting weighting) = 0;
};

// The threaded double SAT (sat.h buildSatFast) and the CPU cut search. `why`: the reason the
// CPU was chosen, for the report ("--cpu", "no Vulkan device", ...; "" for none).
class CpuTableBuilder final : public TableBuilder {
public:
    explicit CpuTableBuilder(std::string why = "") : why_(std::move(why)) {}
    LightTables build(const EnvMap& map, Weighting weighting) override;

private:
    std::string why_;
};

class LightGenerator {
public:
    // Builds the tables of `map`, which must outlive the generator.
    LightGenerator(const EnvMap& map, Weighting weighting, TableBuilder& builder);
    ~LightGenerator();
    LightGenerator(const LightGenerator&) = delete;
    LightGenerator& operator=(const LightGenerator&) = delete;

    // Throws std::invalid_argument with lightSetProblem's line.
    LightSet generate(const LightSetOptions& options);

    // The lights of `regions` (a nested set's leavesAtCount, the viewer's slots), refit as
    // `refit` says (up to kMaxRefitLights): what generate() gives for those leaves.
    std::vector<Light> lightsOf(const std::vector<Box>& regions, Centroid centroid, Refit refit);
    // The map's refit, built on first use; shared so that a nested set can refit later counts.
    // Threads: refit() and lightsOf() may run beside generate() on another thread (the viewer's
    // main thread and its worker); the fit is built once, under std::call_once.
    std::shared_ptr<const IrradianceRefit> refit();

    const SummedAreaTable& sat() const { return tables_.sat; }
    const EnvMap& map() const { return map_; }
    Weighting weighting() const { return weighting_; }
    double satMs() const { return tables_.satMs; }
    const std::string& satHow() const { return tables_.satHow; }
    const std::string& cutsHow() const { return tables_.cutsHow; }
    bool gpuCuts() const { return tables_.cuts != nullptr; }

private:
    const EnvMap& map_;
    Weighting weighting_;
    LightTables tables_;
    std::once_flag refitOnce_;
    std::shared_ptr<const IrradianceRefit> refit_;
};

// What an export records of `set`, made by generate(options) from `map` with `weighting`, read
// from `probe` (its layout): the source, sizes, options, whether the refit was applied, and the
// angular radii when measured. The CLI's `lights` and Python's LightSet write the same.
ExportInfo exportInfo(const EnvMap& map, const ProbeInfo& probe, Weighting weighting, const LightSetOptions& options,
                      const LightSet& set);

}  // namespace envlight
