// Fast HDR -> 8-bit display conversion for interactive use (the viewer tone-maps a 1280x720
// frame every time the camera moves). Bit-identical to core/image/filmic.h's toneMapFilmic for the
// ACES curve: it is the same function (acesFilmic, srgbEncode, lround(255 v)), evaluated once
// per output level instead of once per pixel.
//
// Why that is exact: for a fixed exposure, level(x) = lround(255 srgbEncode(curve(2^ev x))) is a
// non-decreasing step function of x (every factor is monotone), so it is fully described by the
// 255 smallest inputs reaching levels 1..255. Those thresholds are found by bisection down to
// adjacent doubles; a pixel's level is the number of thresholds <= its value. A 64 Ki-entry table
// over the top 16 bits of the float (sign, exponent, 7 mantissa bits) answers almost every pixel
// directly; buckets that straddle a threshold fall back to a short search.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/envmap.h"

namespace envlight {

enum class ToneCurve {
    Aces,   // Narkowicz's ACES fit (core/image/filmic.h), as `envlight render` writes PNGs
    Clamp,  // linear, clipped at 1 (what core/image/preview.h does for maps)
};
const char* toneCurveName(ToneCurve c);  // "aces", "clamp"

class DisplayToneMap {
public:
    // exposureEv is clamped to [-64, 64].
    DisplayToneMap(double exposureEv, ToneCurve curve);

    // The 8-bit sRGB level of one linear value (NaN and values <= 0 give 0, +Inf gives 255).
    uint8_t level(float linear) const {
        const uint32_t bucket = bitsOf(linear) >> 16;
        const uint16_t e = table_[bucket];
        if (e < 256) return uint8_t(e);
        return levelFrom(linear, e - 256);  // straddling bucket: levels e-256 or above
    }
    // The exact function the table encodes, in double; the definition the tests check against.
    static uint8_t reference(double linear, double exposureEv, ToneCurve curve);

    // Interleaved RGB floats -> RGBA8 (alpha 255), `pixels` pixels.
    void toRgba8(const float* rgb, size_t pixels, uint8_t* rgba) const;

    double exposureEv() const { return ev_; }
    ToneCurve curve() const { return curve_; }

private:
    static uint32_t bitsOf(float f);
    uint8_t levelFrom(float v, int from) const;
    double ev_;
    ToneCurve curve_;
    std::array<double, 256> threshold_{};  // threshold_[k]: smallest input of level >= k (k >= 1)
    std::vector<uint16_t> table_;          // per bucket: the level, or 256 + lowest level if split
};

// Whole image, RGBA8 row-major (row 0 at the top), as a texture upload wants it.
std::vector<uint8_t> toneMapRgba8(const EnvMap& image, double exposureEv, ToneCurve curve);

}  // namespace envlight
