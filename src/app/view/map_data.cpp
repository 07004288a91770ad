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
    LightSetOptions o;
    o.method = method;
    o.split = split;
    o.count = kMaxLights;  // a power of two, so valid for dfs as well
    o.refit = Refit::None;  // only the partition is kept: each count's lights are refit on their own
    auto p = std::make_shared<const Partition>(generator->generate(o).partition);
    if (ms) *ms = msSince(t0);
    std::lock_guard<std::mutex> lock(mutex_);
    partitions_[{method, split}] = p;
    return p;
}

std::shared_ptr<MapData> loadMapData(const std::string& arg, const app::GlobalOptions& g, TableBuilder& tables,
                                     Refit refit) {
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
    d->generator = std::make_unique<LightGenerator>(d->map, w, tables);
    d->satMs = msSince(t0);
    t0 = std::chrono::steady_clock::now();
    IrradianceOptions io;
    io.weighting = w;
    d->irradiance = std::make_unique<IrradianceReference>(d->map, io);
    d->refit = refit;
    if (refit == Refit::Irradiance) (void)d->generator->refit();
    d->irradianceMs = msSince(t0);
    return d;
}

}  // namespace envlight::view
