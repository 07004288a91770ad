#include "core/lights/light_set.h"

#include <algorithm>
#include <climits>
#include <cstdio>
#include <stdexcept>

#include "core/lights/light_size.h"
#include "core/timing.h"

namespace envlight {

std::string lightSetProblem(const LightSetOptions& o) { return lightCountProblem(o.count, o.split); }

LightTables CpuTableBuilder::build(const EnvMap& map, Weighting weighting) {
    const auto t0 = Clock::now();
    LightTables t;
    t.sat = buildSatFast(map, kAllChannels, weighting);
    t.satMs = msSince(t0);
    char buf[64];
    std::snprintf(buf, sizeof buf, "CPU threaded double %.1f ms", t.satMs);
    t.satHow = buf;
    if (!why_.empty()) t.satHow += " (" + why_ + ")";
    return t;
}

LightGenerator::LightGenerator(const EnvMap& map, Weighting weighting, TableBuilder& builder)
    : map_(map), weighting_(weighting), tables_(builder.build(map, weighting)) {}

LightGenerator::~LightGenerator() = default;

std::shared_ptr<const IrradianceRefit> LightGenerator::refit() {
    std::call_once(refitOnce_, [this] {
        RefitOptions ro;
        ro.weighting = weighting_;
        refit_ = std::make_shared<const IrradianceRefit>(map_, ro);
    });
    return refit_;
}

std::string refitSkippedWarning(int64_t lights) {
    return "the refit is skipped above " + std::to_string(kMaxRefitLights) + " lights (" + std::to_string(lights) +
           " here: its matrix grows as N^2); these are the papers' intensities";
}

std::vector<std::string> partitionWarnings(const Partition& p) {
    std::vector<std::string> w;
    if (p.clamped) w.push_back(p.warning);
    if (!(p.totalEnergy > 0)) w.push_back("the map is black (no positive radiance): every light has zero power");
    return w;
}

std::vector<Light> LightGenerator::lightsOf(const std::vector<Box>& regions, Centroid centroid, Refit r) {
    std::vector<Light> lights = computeLights(tables_.sat, regions, centroid);
    if (r == Refit::Irradiance && int64_t(lights.size()) <= kMaxRefitLights) lights = refit()->apply(lights);
    return lights;
}

LightSet LightGenerator::generate(const LightSetOptions& o) {
    if (const std::string why = lightSetProblem(o); !why.empty()) throw std::invalid_argument(why);
    LightSet ls;
    // A count is capped before any work is sized by it. Greedy: no map yields more lights than
    // pixels (one per pixel), so the cap changes nothing. Dfs: the depth is log2(count) and the
    // recursion stops by itself where regions are 1 pixel, so any power of two above the
    // pixels gives the same set; 2^30 is the largest an int holds.
    const int64_t pixels = std::min<int64_t>(int64_t(map_.width) * map_.height, INT_MAX);
    const int64_t count = std::min(o.count, o.split == Split::Greedy ? pixels : int64_t(1) << 30);
    PartitionOptions po;
    po.method = o.method;
    po.split = o.split;
    po.count = int(count);
    const auto t0 = Clock::now();
    ls.partition = tables_.cuts ? partitionMap(tables_.sat, po, *tables_.cuts) : partitionMap(tables_.sat, po);
    ls.cutsMs = msSince(t0);
    if (count < o.count) {
        ls.partition.clamped = true;
        // partitionMap's wording, with the count as asked.
        const std::string n = std::to_string(ls.partition.produced());
        ls.partition.warning = "requested " + std::to_string(o.count) + " lights, " +
                               (o.split == Split::Greedy ? "the map yields at most " + n + " (one per pixel)"
                                                         : "the dfs split yields " + n + " (regions of 1 pixel cannot be split)");
    }
    ls.warnings = partitionWarnings(ls.partition);

    const auto t1 = Clock::now();
    ls.lights = computeLights(tables_.sat, ls.partition.leaves, o.centroid);
    ls.lightsMs = msSince(t1);
    if (o.refit == Refit::Irradiance) {
        if (int64_t(ls.lights.size()) > kMaxRefitLights) {
            ls.warnings.push_back(refitSkippedWarning(int64_t(ls.lights.size())));
        } else {
            const auto t2 = Clock::now();
            ls.unrefit = ls.lights;
            ls.lights = refit()->apply(ls.unrefit, &ls.refitStats);
            ls.refitted = true;
            ls.refitMs = msSince(t2);
        }
    }
    if (o.angularRadii) ls.angularRadii = energyAngularRadii(map_, ls.lights);
    return ls;
}

}  // namespace envlight
