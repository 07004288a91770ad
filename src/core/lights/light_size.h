// How large a light looks: the angular radius of its region, and the radius its energy actually
// spreads over. Soft shadows (the raster's PCSS, core/render/shadow_setup.h) and USD's
// DistantLight `angle` (core/lights/export.h) both size a light this way.
#pragma once

#include <vector>

#include "core/envmap.h"
#include "core/lights/lights.h"

namespace envlight {

// Angular radius of the disk with the light region's solid angle: Omega = 2 pi (1 - cos a).
double regionAngularRadius(const Light& light);

// Per light, the angular radius its energy actually spreads over: sqrt(2) x the luminance-
// weighted RMS angle between the region's pixels and the light's direction (a uniform disk of
// radius a has RMS angle a / sqrt(2)), never more than regionAngularRadius. A region holding the
// sun and a large patch of dim sky thus casts nearly the sun's sharp shadow, not the blur of the
// whole patch. One pass over the map (the regions tile it). Lights without energy, or whose
// region lies outside the map, get regionAngularRadius.
std::vector<double> energyAngularRadii(const EnvMap& map, const std::vector<Light>& lights);

}  // namespace envlight
