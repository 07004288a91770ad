// HDR render -> 8-bit display image: exposure in EV stops, the ACES filmic curve (Narkowicz's
// 2015 fit, applied per channel), sRGB encoding. Used for PNG output of renders.
#pragma once

#include <vector>

#include "core/envmap.h"
#include "core/io/image_io.h"

namespace envlight {

// Narkowicz: x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14), clamped to [0, 1]; 0 for x <= 0.
double acesFilmic(double x);
// The sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
double srgbEncode(double linear);

// Auto exposure: the EV that maps the log-average luminance of the masked pixels (mask[k] > 0.5;
// all pixels if mask is empty or masks none) to middle grey 0.18. 0 for a black image.
double autoExposureEv(const EnvMap& image, const std::vector<float>& mask = {});

// Each channel: srgbEncode(acesFilmic(2^ev * value)) rounded to 8 bits.
Rgb8Image toneMapFilmic(const EnvMap& image, double ev);

}  // namespace envlight
