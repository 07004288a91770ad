// Tone mapping and contact sheets of HDR renders, for side-by-side comparisons: every tile gets
// the same exposure, so brightness differences between tiles are real differences.
#pragma once

#include <vector>

#include "core/envmap.h"
#include "core/io/image_io.h"

namespace envlight {

// 8-bit sRGB of clamp(exposure * L, 0, 1) per channel (sRGB transfer function, no curve: what
// is over 1 clips, so the highlights a light set gets wrong show as they are).
Rgb8Image toneMap(const EnvMap& image, double exposure);

// An exposure that maps the `percentile` (0..1) luminance of `image` to 0.8 white; 1 for a
// black image.
double autoExposure(const EnvMap& image, double percentile = 0.95);

// Tiles (rows x columns, all the same size; nullptr = a grey tile) with `gap` grey pixels
// between them, each tone-mapped with `exposure`. Throws std::logic_error on ragged rows
// or differing sizes.
Rgb8Image contactSheet(const std::vector<std::vector<const EnvMap*>>& tiles, double exposure, int gap = 4);

}  // namespace envlight
