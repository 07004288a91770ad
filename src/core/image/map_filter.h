// Smaller copies of a lat-long map that keep its integral: the renderer's fit of a map into a
// device's texture limits, the prefiltered chain's levels, and the smooth part of the split-sum
// specular (core/render/split_sum.h) all shrink maps this way.
#pragma once

#include <glm/vec3.hpp>

#include "core/envmap.h"

namespace envlight {

// The map at half the width and height (rounded down, at least 1): each pixel the mean of the
// 2x2 it covers, the last row or column repeated for odd sizes.
EnvMap halveMap(const EnvMap& m);

// The map's radiance toward unit direction d, bilinear between texel centres ((i + 1/2) / W in
// phi, wrapping across the seam; (j + 1/2) / H in theta, clamped at the poles): what a GPU
// sampler with linear filtering, repeat in u and clamp in v, returns. The background every
// renderer draws (the raster's background pass, the reference renderers' camera misses), so
// that their images agree where a pixel mixes geometry and sky.
glm::dvec3 bilinearRadiance(const EnvMap& map, const glm::dvec3& d);

// The map with every pixel of luminance Y above `threshold` scaled to luminance `threshold`
// (its colour kept; INFINITY: no clipping), resampled to at most maxWidth wide: each map pixel
// averaged, weighted by its solid angle, into the pixel of the smaller map that contains its
// centre. One pass, memory of the output only, so 8192 x 4096 maps cost no full-size copy.
// Throws std::invalid_argument for an empty map or maxWidth < 1.
EnvMap smoothPart(const EnvMap& map, double threshold, int maxWidth);

}  // namespace envlight
