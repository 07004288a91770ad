#include "core/image/filmic.h"

#include <algorithm>
#include <cmath>

namespace envlight {

double acesFilmic(double x) {
    if (!(x > 0)) return 0.0;
    const double y = (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14);
    return std::clamp(y, 0.0, 1.0);
}

double srgbEncode(double v) {
    v = std::clamp(v, 0.0, 1.0);
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

double autoExposureEv(const EnvMap& image, const std::vector<float>& mask) {
    const size_t n = image.pixelCount();
    bool anyMasked = false;
    if (mask.size() == n)
        for (float a : mask) anyMasked |= a > 0.5f;
    double sumLog = 0;
    size_t count = 0;
    for (size_t k = 0; k < n; ++k) {
        if (anyMasked && !(mask[k] > 0.5f)) continue;
        const float* p = image.rgb.data() + 3 * k;
        const double Y = luminance(p[0], p[1], p[2]);
        sumLog += std::log2(std::max(Y, 1e-6));  // the floor keeps black pixels from dominating
        ++count;
    }
    if (count == 0) return 0.0;
    const double logAvg = sumLog / double(count);
    if (logAvg <= std::log2(1e-6) + 1e-9) return 0.0;
    return std::log2(0.18) - logAvg;
}

Rgb8Image toneMapFilmic(const EnvMap& image, double ev) {
    Rgb8Image out(image.width, image.height);
    const double scale = std::exp2(ev);
    for (size_t k = 0; k < image.pixelCount(); ++k)
        for (int c = 0; c < 3; ++c) {
            const double v = srgbEncode(acesFilmic(scale * double(image.rgb[3 * k + size_t(c)])));
            out.pixels[3 * k + size_t(c)] = uint8_t(std::lround(v * 255.0));
        }
    return out;
}

}  // namespace envlight
