// The GPU's tables for the light-set pipeline (core/lights/light_set.h): the SAT built by the
// compute shaders of sat_gpu.h, and the cut search of cuts_gpu.h on the tables it leaves on the
// device, when the cut channels fit there beside the others (else the CPU's, with the reason).
#pragma once

#include "core/lights/light_set.h"
#include "gpu/lights/sat_gpu.h"
#include "gpu/vk/device.h"

namespace envlight::gpu {

class GpuTableBuilder final : public TableBuilder {
public:
    // Both must outlive the builder and every table it builds; used from the calling thread.
    GpuTableBuilder(Context& ctx, GpuSatBuilder& satBuilder) : ctx_(ctx), sat_(satBuilder) {}
    LightTables build(const EnvMap& map, Weighting weighting) override;

private:
    Context& ctx_;
    GpuSatBuilder& sat_;
};

}  // namespace envlight::gpu
