#include "app/view/map_data.h"

#include <chrono>
#include <filesystem>

#include "core/timing.h"

namespace envlight::view {

std::shared_ptr<const Partition> MapData::partition(Method method, Split split, double* ms) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        auto it = partitions_.find({method, split});
        if (it != partitions_.end()) {
            if (ms) *ms = 0;
            return it->second;
        }
    }
    const auto t0 = std::chrono::steady_clock::now();
    app::LightSetOptions o;
    o.method = method;
    o.split = split;
    o.count = kMaxLights;  // a power of two, so valid for dfs as well
    auto p = std::make_shared<const Partition>(generator->generate(o).partition);
    if (ms) *ms = msSince(t0);
    std::lock_guard<std::mutex> lock(mutex_);
    partitions_[{method, split}] = p;
    return p;
}

std::shared_ptr<MapData> loadMapData(const std::string& arg, const app::GlobalOptions& g,
                                     const app::LightDevice& device, bool refit) {
    auto d = std::make_shared<MapData>();
    d->arg = arg;
    d->options = g;
    auto t0 = std::chrono::steady_clock::now();
    d->map = app::loadMapArg(arg, d->options).map;
    d->loadMs = msSince(t0);
    const std::string name =
        arg.rfind("builtin:", 0) == 0 ? arg : std::filesystem::path(arg).filename().string();
    d->label = name + " (" + std::to_string(d->map.width) + "x" + std::to_string(d->map.height) + ")";
    const Weighting w = app::parseWeighting(d->options.weighting);
    t0 = std::chrono::steady_clock::now();
    d->generator = std::make_unique<app::LightGenerator>(d->map, w, device);
    d->satMs = msSince(t0);
    t0 = std::chrono::steady_clock::now();
    IrradianceOptions io;
    io.weighting = w;
    d->irradiance = std::make_unique<IrradianceReference>(d->map, io);
    if (refit) {
        RefitOptions ro;
        ro.weighting = w;
        d->refit = std::make_unique<IrradianceRefit>(d->map, ro);
    }
    d->irradianceMs = msSince(t0);
    return d;
}

}  // namespace envlight::view
