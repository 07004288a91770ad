#include "core/image/map_filter.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "core/frame.h"
#include "core/parallel.h"

namespace envlight {

EnvMap halveMap(const EnvMap& m) {
    EnvMap h;
    h.width = std::max(1, m.width / 2);
    h.height = std::max(1, m.height / 2);
    h.source = m.source;
    h.rgb.assign(h.pixelCount() * 3, 0.0f);
    for (int y = 0; y < h.height; ++y)
        for (int x = 0; x < h.width; ++x)
            for (int c = 0; c < 3; ++c) {
                double sum = 0;
                int n = 0;
                for (int dy = 0; dy < 2; ++dy)
                    for (int dx = 0; dx < 2; ++dx) {
                        const int sx = std::min(2 * x + dx, m.width - 1), sy = std::min(2 * y + dy, m.height - 1);
                        sum += m.pixel(sx, sy)[c];
                        ++n;
                    }
                h.pixel(x, y)[c] = float(sum / n);
            }
    return h;
}

namespace {
// The factor that takes a pixel of luminance Y to its L_lo: min(1, T / Y).
inline double lowFactor(double Y, double threshold) { return Y > threshold ? threshold / Y : 1.0; }
}  // namespace

EnvMap smoothPart(const EnvMap& map, double threshold, int maxWidth) {
    if (map.width < 1 || map.height < 1 || maxWidth < 1 || map.rgb.size() != map.pixelCount() * 3)
        throw std::invalid_argument("smoothPart: empty map");
    EnvMap out;
    out.source = map.source;
    out.width = std::min(map.width, maxWidth);
    out.height = std::max(1, int((int64_t(map.height) * out.width + map.width / 2) / map.width));
    out.rgb.assign(out.pixelCount() * 3, 0.0f);
    // Output row yo gathers the map rows whose centre it contains: y with y * Ho / H == yo.
    parallelRows(out.height, [&](int yo) {
        const int y0 = int((int64_t(yo) * map.height + out.height - 1) / out.height);
        const int y1 = std::min(map.height, int((int64_t(yo + 1) * map.height + out.height - 1) / out.height));
        std::vector<double> sum(size_t(out.width) * 3, 0.0), wsum(size_t(out.width), 0.0);
        for (int y = y0; y < y1; ++y) {
            const double dOmega = pixelSolidAngleExact(y, map.width, map.height);
            for (int x = 0; x < map.width; ++x) {
                const float* p = map.pixel(x, y);
                const double k = lowFactor(luminance(p[0], p[1], p[2]), threshold) * dOmega;
                const size_t xo = size_t(int64_t(x) * out.width / map.width);
                for (int c = 0; c < 3; ++c) sum[3 * xo + size_t(c)] += k * p[c];
                wsum[xo] += dOmega;
            }
        }
        for (int xo = 0; xo < out.width; ++xo)
            for (int c = 0; c < 3; ++c)
                out.pixel(xo, yo)[c] = wsum[size_t(xo)] > 0 ? float(sum[3 * size_t(xo) + size_t(c)] / wsum[size_t(xo)]) : 0.0f;
    });
    return out;
}

glm::dvec3 bilinearRadiance(const EnvMap& map, const glm::dvec3& d) {
    double theta, phi;
    thetaPhiFromDirection(d, theta, phi);
    const double x = phi / kTwoPi * map.width - 0.5, y = theta / kPi * map.height - 0.5;
    const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    const double fx = x - x0, fy = y - y0;
    glm::dvec3 sum(0.0);
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            const int u = ((x0 + i) % map.width + map.width) % map.width;
            const int v = std::clamp(y0 + j, 0, map.height - 1);
            const double w = (i ? fx : 1 - fx) * (j ? fy : 1 - fy);
            const float* p = map.pixel(u, v);
            sum += w * glm::dvec3(p[0], p[1], p[2]);
        }
    return sum;
}

}  // namespace envlight
