// envlight.LightSet: the lights of one map, their split tree (for at_count), and what the
// exports record about how they were made.
#pragma once

#include <nanobind/nanobind.h>

#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/lights/cuts.h"
#include "core/lights/export.h"
#include "core/lights/light_set.h"
#include "core/lights/lights.h"
#include "core/lights/refit.h"

namespace envlight::py {

namespace nb = nanobind;

// Shared by a set and the sets at_count() makes from it. Holds no SAT: every node's light is
// computed once (O(1) each) when the set is made, so at_count(n) is O(n) lookups.
struct SplitTree {
    Partition partition;
    ExportInfo info;  // countRequested is per set
    std::vector<Light> nodeLights;  // index = node index in partition.nodes (the papers' intensities)
    std::shared_ptr<const IrradianceRefit> refit;  // info.refit == Irradiance: the map's fit irradiance
    // Boxes of one tree are distinct: children are strictly inside their parent, and the nodes
    // that are not ancestors of one another are disjoint.
    struct BoxHash {
        size_t operator()(const Box& b) const {
            uint64_t h = 1469598103934665603ull;
            for (int v : {b.x0, b.y0, b.x1, b.y1}) h = (h ^ uint32_t(v)) * 1099511628211ull;
            return size_t(h);
        }
    };
    std::unordered_map<Box, int, BoxHash> nodeOfBox;
};

struct PyLightSet {
    std::shared_ptr<const SplitTree> tree;
    std::vector<Light> lights;
    // Each light's energy angular radius (USD's angle), for the set lights() made; at_count
    // sets export their regions' disks, as they have no map to measure.
    std::vector<double> angularRadii;
    int64_t countRequested = 0;
    bool refitted = false;  // the refit was applied to this set (asked for, and at most kMaxRefitLights)

    ExportInfo info() const;
    PyLightSet atCount(int n) const;
};

// The core's pipeline (core/lights/light_set.h) on the CPU, as the CLI's CPU path, plus the
// split tree's node lights for at_count. `probe`: how the map was read, for the exports.
// Throws std::invalid_argument for options lightSetProblem refuses. `warnings`: the pipeline's.
PyLightSet makeLightSet(const EnvMap& map, const std::string& source, const LightSetOptions& options,
                        Weighting weighting, const ProbeInfo& probe, std::vector<std::string>& warnings);

void bindLightSet(nb::module_& m);

}  // namespace envlight::py
