#include "core/reference/env_sampler.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/frame.h"

namespace envlight {

EnvSampler::EnvSampler(const EnvMap& map) : map_(map), width_(map.width), height_(map.height) {
    if (width_ <= 0 || height_ <= 0 || map.rgb.size() != map.pixelCount() * 3)
        throw std::logic_error("EnvSampler: empty or inconsistent map");
    const size_t W = size_t(width_), H = size_t(height_);
    rowCdf_.assign(H + 1, 0.0);
    colCdf_.assign(H * (W + 1), 0.0);
    cosEdge_.resize(H + 1);
    for (size_t v = 0; v <= H; ++v) cosEdge_[v] = std::cos(kPi * double(v) / double(H));
    // Exact endpoints: the poles must be exactly +-1 so that the first and last rows cover the caps.
    cosEdge_[0] = 1.0;
    cosEdge_[H] = -1.0;
    for (size_t v = 0; v < H; ++v) {
        const double dOmega = pixelSolidAngleExact(int(v), width_, height_);
        double* cdf = &colCdf_[v * (W + 1)];
        for (size_t u = 0; u < W; ++u) {
            const float* p = map.pixel(int(u), int(v));
            cdf[u + 1] = cdf[u] + luminance(p[0], p[1], p[2]) * dOmega;
        }
        rowCdf_[v + 1] = rowCdf_[v] + cdf[W];
    }
    total_ = rowCdf_[H];
}

namespace {
// Index i with cdf[i] <= x < cdf[i + 1] among n intervals, for 0 <= x < cdf[n]; intervals of
// zero mass are never returned (upper_bound skips equal entries).
size_t findInterval(const double* cdf, size_t n, double x) {
    const size_t i = size_t(std::upper_bound(cdf, cdf + n + 1, x) - cdf);
    return std::min(i == 0 ? 0 : i - 1, n - 1);
}
}  // namespace

EnvSample EnvSampler::sample(double u1, double u2) const {
    EnvSample s;
    if (!(total_ > 0)) return s;
    const size_t W = size_t(width_), H = size_t(height_);
    const double xr = u1 * total_;
    const size_t v = findInterval(rowCdf_.data(), H, xr);
    const double rowMass = rowCdf_[v + 1] - rowCdf_[v];
    const double tRow = std::clamp((xr - rowCdf_[v]) / rowMass, 0.0, 1.0);

    const double* cdf = &colCdf_[v * (W + 1)];
    const double xc = u2 * cdf[W];
    const size_t u = findInterval(cdf, W, xc);
    const double tCol = std::clamp((xc - cdf[u]) / (cdf[u + 1] - cdf[u]), 0.0, 1.0);

    // Uniform in phi and in cos theta inside the pixel = uniform in solid angle (header).
    const double phi = kTwoPi * (double(u) + tCol) / double(W);
    const double cosT = cosEdge_[v] + tRow * (cosEdge_[v + 1] - cosEdge_[v]);
    const double sinT = std::sqrt(std::max(0.0, 1.0 - cosT * cosT));
    s.direction = {std::sin(phi) * sinT, cosT, -std::cos(phi) * sinT};
    const float* p = map_.pixel(int(u), int(v));
    s.radiance = {p[0], p[1], p[2]};
    s.pdf = luminance(p[0], p[1], p[2]) / total_;
    s.u = int(u);
    s.v = int(v);
    return s;
}

void EnvSampler::pixelOf(const glm::dvec3& d, int& u, int& v) const { pixelOfDirection(d, width_, height_, u, v); }

double EnvSampler::pdf(const glm::dvec3& d) const {
    if (!(total_ > 0)) return 0.0;
    int u, v;
    pixelOf(d, u, v);
    const float* p = map_.pixel(u, v);
    return luminance(p[0], p[1], p[2]) / total_;
}

glm::dvec3 EnvSampler::radiance(const glm::dvec3& d) const {
    int u, v;
    pixelOf(d, u, v);
    const float* p = map_.pixel(u, v);
    return {p[0], p[1], p[2]};
}

glm::dvec3 EnvSampler::radianceAndPdf(const glm::dvec3& d, double& pdf) const {
    int u, v;
    pixelOf(d, u, v);
    const float* p = map_.pixel(u, v);
    pdf = total_ > 0 ? luminance(p[0], p[1], p[2]) / total_ : 0.0;
    return {p[0], p[1], p[2]};
}

}  // namespace envlight
