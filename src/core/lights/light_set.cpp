#include "core/lights/light_set.h"

#include <algorithm>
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
    PartitionOptions po;
    po.method = o.method;
    po.split = o.split;
    po.count = o.count;  // any size: partitionMap sizes nothing by it, and says when the map yields fewer
    const auto t0 = Clock::now();
    ls.partition = tables_.cuts ? partitionMap(tables_.sat, po, *tables_.cuts) : partitionMap(tables_.sat, po);
    ls.cutsMs = msSince(t0);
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

ExportInfo exportInfo(const EnvMap& map, const ProbeInfo& probe, Weighting weighting, const LightSetOptions& o,
                      const LightSet& set) {
    ExportInfo info;
    info.source = map.source;
    info.width = map.width;
    info.height = map.height;
    info.layout.projection = projectionName(probe.projection);
    info.layout.reason = probe.reason;
    info.layout.width = probe.sourceWidth;
    info.layout.height = probe.sourceHeight;
    info.layout.rotateDegrees = probe.rotateDegrees;
    info.layout.resampled = probe.resampled;
    info.method = o.method;
    info.split = o.split;
    info.centroid = o.centroid;
    info.weighting = weighting;
    info.countRequested = o.count;
    info.refit = set.refitted ? Refit::Irradiance : Refit::None;
    info.angularRadii = set.angularRadii;
    return info;
}

}  // namespace envlight
