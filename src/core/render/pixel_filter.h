// What a pixel's value stands for: the radiance through its centre, or its average over the
// pixel's square (a box filter, what path tracers' ground truths give). Shared by the raster
// renderer (gpu/raster/raster.h RasterOptions::pixelFilter) and the reference renderers.
#pragma once

namespace envlight {

enum class PixelFilter { Centre, Box };

inline const char* pixelFilterName(PixelFilter f) { return f == PixelFilter::Box ? "box" : "centre"; }

}  // namespace envlight
