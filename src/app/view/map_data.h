// Everything the viewer derives from one environment map, built on the worker thread: the map,
// its SAT (core/lights/light_set.h's LightGenerator, with the tables the viewer gives it: the
// worker's own Vulkan context on a GPU, the CPU on a CPU device such as lavapipe, as on the
// command line),
// the irradiance reference of core/lights/irradiance.h, and the nested partitions per (method,
// split).
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "app/common.h"
#include "core/lights/light_set.h"
#include "app/view/thumbnail.h"
#include "core/lights/irradiance.h"

namespace envlight::view {

// The slider's range: one partition of this many lights serves every count (nested sets).
constexpr int kMaxLights = 1024;

struct MapData {
    std::string arg;             // as given: a path or builtin:sky[:WxH]
    std::string label;           // for the panel: file name and size
    app::GlobalOptions options;  // a copy of the command line's
    EnvMap map;
    std::unique_ptr<LightGenerator> generator;  // references `map`: declared after it
    std::unique_ptr<IrradianceReference> irradiance;
    Refit refit = Refit::None;  // ViewOptions::refit; its fit is built with the map (worker thread)
    double loadMs = 0, satMs = 0, irradianceMs = 0;
    ThumbnailCache thumbnail;  // worker thread only

    // One kMaxLights partition per (method, split), made on first use (worker thread only).
    std::shared_ptr<const Partition> partition(Method method, Split split, double* ms = nullptr);

private:
    std::mutex mutex_;
    std::map<std::pair<Method, Split>, std::shared_ptr<const Partition>> partitions_;
};

// Loads `arg` (loadMapArg: files, builtin:sky) and builds the SAT (with `tables`) and the
// irradiance reference. Throws what loading throws (InputError for a bad file) with a one-line
// message. refit Irradiance: also the map's fit irradiance of core/lights/refit.h.
std::shared_ptr<MapData> loadMapData(const std::string& arg, const app::GlobalOptions& g, TableBuilder& tables,
                                     Refit refit);

}  // namespace envlight::view
