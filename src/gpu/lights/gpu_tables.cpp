#include "gpu/lights/gpu_tables.h"

#include <cstdio>
#include <memory>
#include <string>

#include "core/timing.h"
#include "gpu/lights/cuts_gpu.h"

namespace envlight::gpu {

namespace {

// The cut search with the device tables it reads: the evaluator references them, so both live
// in one object that the pipeline owns.
class ResidentCuts final : public CutEvaluator {
public:
    GpuSatTables tables;
    std::unique_ptr<GpuCutEvaluator> evaluator;
    void bestCuts(Method method, const std::vector<Box>& regions, std::vector<CutChoice>& out) override {
        evaluator->bestCuts(method, regions, out);
    }
};

}  // namespace

LightTables GpuTableBuilder::build(const EnvMap& map, Weighting weighting) {
    const auto t0 = Clock::now();
    LightTables t;
    auto cuts = std::make_unique<ResidentCuts>();
    GpuSatTiming timing;
    t.sat = sat_.build(map, kAllChannels, weighting, &timing, &cuts->tables);
    t.satMs = msSince(t0);
    char buf[256];
    std::snprintf(buf, sizeof buf, "GPU %s: kernels %.1f ms, wall %.1f ms", ctx_.info.name.c_str(), timing.kernelMs,
                  timing.wallMs);
    t.satHow = buf;
    if (cuts->tables.channels == kCutChannels) {
        cuts->evaluator = std::make_unique<GpuCutEvaluator>(ctx_, cuts->tables);
        t.cuts = std::move(cuts);
        t.cutsHow = "GPU";
    } else {
        t.cutsHow = "CPU (the cut tables of a " + std::to_string(map.width) + "x" + std::to_string(map.height) +
                    " map do not fit on " + ctx_.info.name + " beside the others)";
    }
    return t;
}

}  // namespace envlight::gpu
