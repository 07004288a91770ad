#include "core/lights/light_size.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include <glm/geometric.hpp>

#include "core/frame.h"

namespace envlight {

double regionAngularRadius(const Light& light) {
    const double c = std::clamp(1.0 - light.solidAngle / kTwoPi, -1.0, 1.0);
    return std::acos(c);
}

std::vector<double> energyAngularRadii(const EnvMap& map, const std::vector<Light>& lights) {
    std::vector<double> out(lights.size());
    // Per-row and per-column trigonometry once (the same values directionFromThetaPhi computes
    // per pixel, so the result is unchanged), and the lights split over the cores: this runs
    // whenever the lights change (most of a small render's wall time without it).
    std::vector<double> sinPhi(size_t(std::max(map.width, 0))), cosPhi(sinPhi.size());
    for (int x = 0; x < map.width; ++x) {
        const double phi = pixelPhi(x, map.width);
        sinPhi[size_t(x)] = std::sin(phi), cosPhi[size_t(x)] = std::cos(phi);
    }
    auto one = [&](size_t i) {
        const Light& L = lights[i];
        const Box& b = L.region;
        const double region = regionAngularRadius(L);
        if (b.empty() || b.x0 < 0 || b.y0 < 0 || b.x1 > map.width || b.y1 > map.height) {
            out[i] = region;
            return;
        }
        const glm::dvec3 dir = glm::normalize(L.direction);
        double w = 0, w2 = 0;
        for (int y = b.y0; y < b.y1; ++y) {
            const double dOmega = pixelSolidAngleExact(y, map.width, map.height);
            const double theta = pixelTheta(y, map.height);
            const double st = std::sin(theta), ct = std::cos(theta);
            for (int x = b.x0; x < b.x1; ++x) {
                const float* p = map.pixel(x, y);
                const double Y = luminance(p[0], p[1], p[2]) * dOmega;
                if (!(Y > 0)) continue;
                const glm::dvec3 d(sinPhi[size_t(x)] * st, ct, -cosPhi[size_t(x)] * st);
                const double a = std::acos(std::clamp(glm::dot(d, dir), -1.0, 1.0));
                w += Y;
                w2 += Y * a * a;
            }
        }
        out[i] = w > 0 ? std::min(std::sqrt(2.0 * w2 / w), region) : region;
    };
    const size_t threads = std::min<size_t>(std::max(1u, std::thread::hardware_concurrency()), lights.size());
    std::vector<std::thread> pool;
    for (size_t t = 1; t < threads; ++t)
        pool.emplace_back([&, t] {
            for (size_t i = t; i < lights.size(); i += threads) one(i);
        });
    for (size_t i = 0; i < lights.size(); i += std::max<size_t>(threads, 1)) one(i);
    for (std::thread& th : pool) th.join();
    return out;
}

}  // namespace envlight
