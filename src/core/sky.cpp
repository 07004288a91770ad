#include "core/sky.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/frame.h"

namespace envlight {

EnvMap makeDefaultSky(int width, int height, const SkyParams& p) {
    if (width <= 0 || height <= 0) throw std::logic_error("sky size must be positive");
    EnvMap m;
    m.width = width;
    m.height = height;
    m.source = "builtin:sky " + std::to_string(width) + "x" + std::to_string(height);
    m.rgb.resize(m.pixelCount() * 3);
    const glm::dvec3 sun = directionFromThetaPhi(p.sunTheta, p.sunPhi);
    const double cosSun = std::cos(p.sunRadius);
    const float sunTint[3] = {1.0f, 0.92f, 0.80f};
    // A pixel's angular half-diagonal bounds how far its centre can be from a covered point.
    const double pixelAngle = std::hypot(kTwoPi / width, kPi / height);

    for (int v = 0; v < height; ++v) {
        const double theta = pixelTheta(v, height);
        const double elevation = 0.5 * kPi - theta;  // > 0 above the horizon
        float base[3];
        if (elevation >= 0) {
            // Sky: horizon colour blending to zenith colour with sqrt(sin(elevation)).
            const double t = std::sqrt(std::sin(elevation));
            for (int c = 0; c < 3; ++c) base[c] = float(p.horizon[c] * (1 - t) + p.zenith[c] * t);
        } else {
            // Ground: darker towards the nadir.
            const double t = std::sin(-elevation);
            for (int c = 0; c < 3; ++c) base[c] = float(p.ground[c] * (1.0 - 0.5 * t));
        }
        for (int u = 0; u < width; ++u) {
            float* px = m.pixel(u, v);
            const glm::dvec3 d = directionFromThetaPhi(theta, pixelPhi(u, width));
            const double cosToSun = glm::dot(d, sun);
            // Brightening around the sun (a cheap aureole), above the horizon only.
            const double glow = elevation >= 0 ? 2.0 * std::pow(std::max(0.0, cosToSun), 64.0) : 0.0;
            for (int c = 0; c < 3; ++c) px[c] = float(base[c] * (1.0 + glow));
            if (std::acos(std::clamp(cosToSun, -1.0, 1.0)) > p.sunRadius + pixelAngle) continue;
            int covered = 0;
            constexpr int kSub = 8;
            for (int sy = 0; sy < kSub; ++sy)
                for (int sx = 0; sx < kSub; ++sx) {
                    const double th = kPi * (v + (sy + 0.5) / kSub) / height;
                    const double ph = kTwoPi * (u + (sx + 0.5) / kSub) / width;
                    if (glm::dot(directionFromThetaPhi(th, ph), sun) >= cosSun) ++covered;
                }
            const float f = float(covered) / float(kSub * kSub);
            for (int c = 0; c < 3; ++c) px[c] = px[c] * (1 - f) + f * p.sunRadiance * sunTint[c];
        }
    }
    return m;
}

}  // namespace envlight
