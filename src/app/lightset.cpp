#include "app/lightset.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "gpu/cuts_gpu.h"
#include "gpu/sat_gpu.h"
#include "core/timing.h"
#include "gpu/vk_check.h"

namespace envlight::app {

struct LightGenerator::Gpu {
    gpu::GpuSatTables tables;
    std::unique_ptr<gpu::GpuCutEvaluator> evaluator;
};

LightDevice cliLightDevice(const GlobalOptions& g) {
    LightDevice d;
    d.cpuWhy = cpuPathReason(g);
    if (d.cpuWhy.empty()) {
        d.ctx = &context(g);
        d.satBuilder = &satBuilder(g);
    }
    return d;
}

LightGenerator::LightGenerator(const EnvMap& map, Weighting weighting, const LightDevice& device)
    : map_(map), weighting_(weighting) {
    const auto t0 = Clock::now();
    const std::string cpuWhy = device.ctx ? "" : device.cpuWhy;
    {
        if (device.ctx) {
            gpu::Context& ctx = *device.ctx;
            gpu::GpuSatBuilder& builder = *device.satBuilder;
            gpu::GpuSatTiming t;
            gpu_ = std::make_unique<Gpu>();
            sat_ = builder.build(map, kAllChannels, weighting, &t, &gpu_->tables);
            satMs_ = msSince(t0);
            char buf[256];
            std::snprintf(buf, sizeof buf, "GPU %s: kernels %.1f ms, wall %.1f ms", ctx.info.name.c_str(), t.kernelMs,
                          t.wallMs);
            satHow_ = buf;
            if (gpu_->tables.channels == kCutChannels) {
                gpu_->evaluator = std::make_unique<gpu::GpuCutEvaluator>(ctx, gpu_->tables);
                cutsHow_ = "GPU";
            } else {
                cutsHow_ = "CPU (the cut tables of a " + std::to_string(map.width) + "x" + std::to_string(map.height) +
                           " map do not fit on " + ctx.info.name + " beside the others)";
            }
            return;
        }
    }
    sat_ = buildSatFast(map, kAllChannels, weighting);
    satMs_ = msSince(t0);
    char buf[64];
    std::snprintf(buf, sizeof buf, "CPU threaded double %.1f ms", satMs_);
    satHow_ = std::string(buf) + " (" + cpuWhy + ")";
    cutsHow_ = "CPU";
}

LightGenerator::~LightGenerator() = default;

bool LightGenerator::gpuCuts() const { return gpu_ && gpu_->evaluator; }

LightSet LightGenerator::generate(const LightSetOptions& o) {
    PartitionOptions po;
    po.method = o.method;
    po.split = o.split;
    po.count = o.count;
    LightSet ls;
    const auto t0 = Clock::now();
    if (gpuCuts()) {
        ls.partition = partitionMap(sat_, po, *gpu_->evaluator);
    } else {
        ls.partition = partitionMap(sat_, po);
    }
    ls.cutsMs = msSince(t0);
    const auto t1 = Clock::now();
    ls.lights = computeLights(sat_, ls.partition.leaves, o.centroid);
    ls.lightsMs = msSince(t1);
    if (o.refit == Refit::Irradiance) {
        const auto t2 = Clock::now();
        if (!refit_) {
            RefitOptions ro;
            ro.weighting = weighting_;
            refit_ = std::make_unique<IrradianceRefit>(map_, ro);
        }
        ls.unrefit = ls.lights;
        ls.lights = refit_->apply(ls.unrefit, &ls.refitStats);
        ls.refitMs = msSince(t2);
    }
    return ls;
}

}  // namespace envlight::app
