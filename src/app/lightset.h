// The command line's side of the light-set pipeline (core/lights/light_set.h, which holds the
// pipeline and its defaults): where it builds its tables, and the options that choose a set,
// spelled once for lights, render and view.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "app/common.h"
#include "core/lights/light_set.h"

namespace CLI {
class App;
}

namespace envlight::app {

inline constexpr const char* kRefitHelp =
    "Light intensities: irradiance (one scale per light re-solved by non-negative least squares for the map's "
    "diffuse irradiance) or none (the papers' exactly)";

// The command line's tables: on its one GPU context (common.h) unless cpuPathReason(g) gives a
// reason, then on the CPU for that reason.
std::unique_ptr<TableBuilder> cliTableBuilder(const GlobalOptions& g);

// --method, --split, --refit, --centroid and --count as typed, their defaults LightSetOptions's.
struct LightSetArgs {
    std::string method = methodName(LightSetOptions{}.method);
    std::string split = splitName(LightSetOptions{}.split);
    std::string refit = refitName(LightSetOptions{}.refit);
    std::string centroid = centroidName(LightSetOptions{}.centroid);
    int64_t count = LightSetOptions{}.count;

    // Parsed; throws std::invalid_argument "--count: ..." for what lightSetProblem refuses.
    LightSetOptions options() const;
};

// withCount: --count,-n (view has a list of its own); withCentroid: --centroid (lights only).
void addLightSetOptions(CLI::App* cmd, LightSetArgs& args, bool withCount, bool withCentroid);

}  // namespace envlight::app
