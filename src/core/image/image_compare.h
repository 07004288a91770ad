// Comparing a rendered image against a reference, and reading RGBA EXRs (renders with a
// geometry mask; core/io/envmap_io.h writeExr writes them).
//
// Metrics, over the pixels p of the mask M (all pixels, or the geometry pixels) and the three
// channels c, with r = reference, t = test, n = 3 |M|:
//   relRMSE = sqrt( sum (t - r)^2 / sum r^2 )         relative RMSE, one global ratio: unlike a
//                                                      per-pixel relative error, dark pixels do
//                                                      not dominate it and it needs no epsilon
//   PSNR    = 10 log10( peak^2 / MSE ),  MSE = sum (t - r)^2 / n,  peak = max over M of r
//             (the reference's brightest masked value: HDR images have no fixed white)
//   bias    = sum (t - r) / sum r  = (mean t - mean r) / mean r   (signed)
//   relMSE  = (1/n) sum (t - r)^2 / (r^2 + eps),  eps = 0.01      per-value relative MSE
//             (Rousselle et al. 2011): every pixel counts by its relative error, so one
//             specular sun glint, which can hold most of sum (t - r)^2, does not decide it
//             alone. eps (absolute, in the images' units) keeps black pixels finite.
// PSNR is +inf for identical images; relRMSE and bias are NaN if sum r^2 (resp. sum r) is 0.
//
// Geometry mask: the alpha channel "A" of the reference EXR (envlight reference writes 1 where
// the camera ray hit geometry, 0 on the background); a pixel is in the mask when A > 0.5.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/envmap.h"
#include "core/io/envmap_io.h"
#include "core/io/image_io.h"

namespace envlight {

constexpr double kRelMseEpsilon = 0.01;

struct ImageMetrics {
    double relRmse = 0;
    double psnr = 0;
    double bias = 0;
    double relMse = 0;
    double mse = 0;
    double peak = 0;
    int64_t pixels = 0;  // |M|
};

// `mask`: empty = all pixels, else one byte per pixel (non-zero = in). Throws
// std::logic_error if the sizes differ.
ImageMetrics compareImages(const EnvMap& reference, const EnvMap& test, const std::vector<uint8_t>& mask = {});

// The mask without its brightest pixels: of the pixels in `mask` (empty: all), the ceil(fraction
// x count) of largest luminance (Rec. 709 Y of the reference) are left out, ties broken by the
// pixel index so the result is deterministic. With fraction 0.001, a sun's glint on a chrome
// ball (a handful of pixels that can hold most of sum (t - r)^2) cannot decide relRMSE alone.
// Throws std::logic_error for a fraction outside [0, 1) or a mask of the wrong size.
std::vector<uint8_t> withoutBrightestPixels(const EnvMap& reference, const std::vector<uint8_t>& mask, double fraction);

// The pixels of `mask` (the reference's geometry) that the test image covers too (testAlpha >
// 0.5), and in *uncovered the number it does not. Why: a raster and a ray-traced reference
// disagree on coverage where a pixel centre lies within the rasterizer's sub-pixel snapping of
// an edge (1/256 pixel on llvmpipe); such a pixel compares floor with background, a coverage
// tie, not a shading error, and one of them can hold half of a scene's squared error. Pixels
// the test covers outside `mask` are out already. Throws std::logic_error on a size mismatch.
std::vector<uint8_t> withTestCoverage(const std::vector<uint8_t>& mask, const std::vector<float>& testAlpha,
                                      int64_t* uncovered = nullptr);

// Where TEST departs from REF, to look at: per pixel e = (Y(t) - Y(r)) / mean Y(r) over the
// mask (Y: luminance), so a colour means the same share of the scene's brightness wherever it
// is (a relative error per pixel would light up every dark crease). Red where TEST is brighter,
// blue where darker, full at |e| >= scale, black where they agree; pixels outside the mask dark
// grey. Throws std::logic_error on a size mismatch or an empty mask.
Rgb8Image errorMap(const EnvMap& reference, const EnvMap& test, const std::vector<uint8_t>& mask, double scale);

struct RgbaImage {
    EnvMap rgb;
    std::vector<float> alpha;  // empty when the file has no "A" channel
    RepairReport repairs;      // of the RGB channels (NaN / negative values set to 0)
};

// RGB through loadEnvMap (which vets the file: every check and repair of the map loader), then
// the "A" channel if present. Throws InputError.
RgbaImage readExrRgba(const std::string& path, const LoadOptions& options = {});

}  // namespace envlight
