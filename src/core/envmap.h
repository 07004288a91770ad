// An HDR environment map in memory, and the lat-long frame every part of envlight uses.
//
// Frame (OpenEXR / Mitsuba 3 / USD lat-long): +Y up, image centre = +Z... see frame.h for the
// exact formulas. Row 0 is the top of the image (theta near 0, the +Y pole).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace envlight {

struct EnvMap {
    int width = 0;
    int height = 0;
    // Linear radiance, interleaved RGB, row-major, (width * height * 3) floats.
    std::vector<float> rgb;
    // Where the map came from: a file path, or "builtin:sky WxH".
    std::string source;

    size_t pixelCount() const { return size_t(width) * size_t(height); }
    const float* pixel(int u, int v) const { return rgb.data() + (size_t(v) * size_t(width) + size_t(u)) * 3; }
    float* pixel(int u, int v) { return rgb.data() + (size_t(v) * size_t(width) + size_t(u)) * 3; }
};

// Rec. 709 / sRGB-primaries luminance, the Y that pbrt's y() also uses.
inline double luminance(double r, double g, double b) { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }

}  // namespace envlight
