// `envlight view`: the interactive viewer (see docs/viewer.md). A window with the scene
// rendered by gpu/raster/raster.h under N lights of the current map, a Dear ImGui panel, an orbit
// camera, file drops, and a scripted mode for tests and timings.
#pragma once

#include "app/common.h"
#include "app/view/view_options.h"

namespace envlight::view {

// Returns an exit code (app/common.h); throws like the other commands on fatal errors.
int runViewer(const ViewOptions& options, app::GlobalOptions& g);

}  // namespace envlight::view
