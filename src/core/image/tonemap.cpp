#include "core/image/tonemap.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/image/filmic.h"

namespace envlight {

const char* toneCurveName(ToneCurve c) { return c == ToneCurve::Aces ? "aces" : "clamp"; }

uint8_t DisplayToneMap::reference(double x, double ev, ToneCurve curve) {
    const double scaled = std::exp2(ev) * x;
    double v = 0;
    if (curve == ToneCurve::Aces)
        v = acesFilmic(scaled);  // 0 for NaN and x <= 0, as toneMapFilmic
    else
        v = scaled > 0 ? std::min(scaled, 1.0) : 0.0;
    return uint8_t(std::lround(srgbEncode(v) * 255.0));
}

uint32_t DisplayToneMap::bitsOf(float f) {
    uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

DisplayToneMap::DisplayToneMap(double exposureEv, ToneCurve curve)
    : ev_(std::clamp(exposureEv, -64.0, 64.0)), curve_(curve) {
    auto lev = [&](double x) { return int(reference(x, ev_, curve_)); };
    // Thresholds: bisect [lo, hi] with lev(lo) < k <= lev(hi) until the two are adjacent doubles.
    // A level that no finite float reaches gets +Inf. (|ev| <= 64 keeps x^2 in ACES finite.)
    const double top = double(std::numeric_limits<float>::max());
    threshold_[0] = -std::numeric_limits<double>::infinity();
    for (int k = 1; k < 256; ++k) {
        if (lev(top) < k) {
            threshold_[size_t(k)] = std::numeric_limits<double>::infinity();
            continue;
        }
        // Bracket: 0 maps to level 0, so the threshold is at least the smallest positive float.
        const double tiny = double(std::numeric_limits<float>::denorm_min());
        if (lev(tiny) >= k) {
            threshold_[size_t(k)] = tiny;
            continue;
        }
        double lo = tiny, hi = top;
        while (std::nextafter(lo, hi) < hi) {
            // Geometric steps while the bracket spans more than a factor of 4 (it starts at
            // 2^-149 .. 2^128), then plain halving down to adjacent doubles.
            double m = hi / lo > 4 ? std::sqrt(lo) * std::sqrt(hi) : lo + 0.5 * (hi - lo);
            if (!(m > lo && m < hi)) m = std::nextafter(lo, hi);
            (lev(m) >= k ? hi : lo) = m;
        }
        threshold_[size_t(k)] = hi;
    }
    // Bucket table over the float's top 16 bits. Positive buckets are ordered like the values
    // they hold, so the levels at the bucket's two ends bound every level inside it.
    table_.assign(65536, 0);
    for (uint32_t b = 0; b < 32768; ++b) {
        float first, last;
        const uint32_t u0 = b << 16, u1 = (b << 16) | 0xFFFFu;
        std::memcpy(&first, &u0, 4);
        std::memcpy(&last, &u1, 4);
        if (std::isnan(first)) break;  // 0x7FC0... and above: NaN -> 0 (already)
        if (std::isnan(last)) last = std::numeric_limits<float>::infinity();
        const int a = levelFrom(first, 0), z = levelFrom(last, 0);
        table_[b] = uint16_t(a == z ? a : 256 + a);
    }
    // Negative values (sign bit) and negative NaNs stay 0.
}

uint8_t DisplayToneMap::levelFrom(float v, int from) const {
    // Number of thresholds <= v among levels 1..255, starting at level `from` (known <= level).
    if (std::isnan(v)) return 0;
    const double x = double(v);
    const auto it = std::upper_bound(threshold_.begin() + 1 + from, threshold_.end(), x);
    return uint8_t(it - (threshold_.begin() + 1));
}

void DisplayToneMap::toRgba8(const float* rgb, size_t pixels, uint8_t* rgba) const {
    for (size_t k = 0; k < pixels; ++k) {
        rgba[4 * k + 0] = level(rgb[3 * k + 0]);
        rgba[4 * k + 1] = level(rgb[3 * k + 1]);
        rgba[4 * k + 2] = level(rgb[3 * k + 2]);
        rgba[4 * k + 3] = 255;
    }
}

std::vector<uint8_t> toneMapRgba8(const EnvMap& image, double exposureEv, ToneCurve curve) {
    std::vector<uint8_t> out(image.pixelCount() * 4);
    DisplayToneMap(exposureEv, curve).toRgba8(image.rgb.data(), image.pixelCount(), out.data());
    return out;
}

}  // namespace envlight
