// From a map to a light set, the way every front end does it (lights, render, view): the SAT
// is built once per map (GPU when possible, else CPU, and the reason is kept), the cut
// search runs on the GPU evaluator when the cut channels fit on the device, and any number of
// light sets can then be generated from the same tables.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "app/common.h"
#include "core/lights/cuts.h"
#include "core/lights/lights.h"

namespace envlight::app {

struct LightSetOptions {
    Method method = Method::Variance;
    Split split = Split::Greedy;
    int count = 64;
    Centroid centroid = Centroid::Sphere;
};

struct LightSet {
    Partition partition;
    std::vector<Light> lights;
    double cutsMs = 0;    // partitionMap, wall
    double lightsMs = 0;  // computeLights, wall
};

class LightGenerator {
public:
    // Builds the tables of `map` (which must outlive the generator).
    LightGenerator(const EnvMap& map, Weighting weighting, GlobalOptions& g);
    ~LightGenerator();
    LightGenerator(const LightGenerator&) = delete;
    LightGenerator& operator=(const LightGenerator&) = delete;

    // Throws std::invalid_argument for a bad count (see partitionMap).
    LightSet generate(const LightSetOptions& options);

    const SummedAreaTable& sat() const { return sat_; }
    const EnvMap& map() const { return map_; }
    Weighting weighting() const { return weighting_; }
    double satMs() const { return satMs_; }
    // e.g. "GPU llvmpipe (...): kernels 12.3 ms" or "CPU (device lacks shaderFloat64)"
    const std::string& satHow() const { return satHow_; }
    // "GPU" or "CPU (reason)"
    const std::string& cutsHow() const { return cutsHow_; }
    bool gpuCuts() const;

private:
    struct Gpu;
    const EnvMap& map_;
    Weighting weighting_;
    SummedAreaTable sat_;
    double satMs_ = 0;
    std::string satHow_, cutsHow_;
    std::unique_ptr<Gpu> gpu_;
};

}  // namespace envlight::app
