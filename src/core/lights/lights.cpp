#include "core/lights/lights.h"

#include <cmath>
#include <stdexcept>

#include "core/frame.h"

namespace envlight {
namespace {

// Everything a light needs from its region: sums of the per-pixel weights.
struct RegionSums {
    double L = 0, Ltheta = 0, Lphi = 0;  // centred angles, as in the SAT
    double rgb[3] = {0, 0, 0};
    glm::dvec3 Ld{0, 0, 0};
    double solidAngle = 0;
};

Light makeLight(const RegionSums& s, const Box& b, int W, int H, Centroid centroid, double vectorNoise) {
    Light l;
    l.region = b;
    for (int c = 0; c < 3; ++c) l.rgb[c] = s.rgb[c];
    l.luminance = s.L;
    l.solidAngle = s.solidAngle;
    l.thetaMin = kPi * b.y0 / H;
    l.thetaMax = kPi * b.y1 / H;
    l.phiMin = kTwoPi * b.x0 / W;
    l.phiMax = kTwoPi * b.x1 / W;

    const double geoTheta = kPi * double(b.y0 + b.y1) / (2.0 * H);
    const double geoPhi = kPi * double(b.x0 + b.x1) / W;
    glm::dvec3 d;
    if (!(s.L > 0)) {
        d = directionFromThetaPhi(geoTheta, geoPhi);
    } else {
        // The report's centroid: the energy-weighted means of theta and phi (the tables hold
        // theta - pi/2 and phi - pi, hence the offsets).
        const double tc = s.Ltheta / s.L + 0.5 * kPi, pc = s.Lphi / s.L + kPi;
        const double len = std::sqrt(s.Ld.x * s.Ld.x + s.Ld.y * s.Ld.y + s.Ld.z * s.Ld.z);
        // |sum L d| <= sum L: the ratio is the mean resultant length. Below 1e-9 (or below
        // rounding) the vector's direction is noise, so fall back to the (theta, phi) mean.
        if (centroid == Centroid::Sphere && len > 1e-9 * s.L && len > vectorNoise)
            d = s.Ld / len;
        else
            d = directionFromThetaPhi(tc, pc);
    }
    const double n = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    l.direction = d / n;
    thetaPhiFromDirection(l.direction, l.theta, l.phi);
    // atan2 of a tiny negative x gives -1e-17, which + 2*pi rounds to exactly 2*pi; keep the
    // documented [0, 2*pi).
    if (l.phi >= kTwoPi) l.phi = 0.0;
    return l;
}

std::vector<long double> rowSolidAnglePrefix(int W, int H, Weighting weighting) {
    const WeightTables t = pixelWeightTables(W, H, weighting);
    std::vector<long double> prefix(size_t(H) + 1, 0.0L);
    for (int v = 0; v < H; ++v) prefix[size_t(v) + 1] = prefix[size_t(v)] + t.solidAngle[size_t(v)];
    return prefix;
}

}  // namespace

std::vector<Light> computeLights(const SummedAreaTable& sat, const std::vector<Box>& regions, Centroid centroid) {
    constexpr ChannelMask need = kLightChannels | (1u << SAT_LTHETA) | (1u << SAT_LPHI);
    if ((sat.channels() & need) != need)
        throw std::logic_error("computeLights needs the SAT's R, G, B, L, L*theta, L*phi and L*xyz channels");
    const int W = sat.width(), H = sat.height();
    const std::vector<long double> rows = rowSolidAnglePrefix(W, H, sat.weighting());
    const double noise = std::sqrt(std::pow(sat.boxSumErrorBound(SAT_LX), 2) + std::pow(sat.boxSumErrorBound(SAT_LY), 2) +
                                   std::pow(sat.boxSumErrorBound(SAT_LZ), 2));
    std::vector<Light> out;
    out.reserve(regions.size());
    for (const Box& b : regions) {
        if (b.empty() || b.x0 < 0 || b.y0 < 0 || b.x1 > W || b.y1 > H)
            throw std::logic_error("computeLights: region outside the map");
        RegionSums s;
        s.L = sat.boxSum(SAT_L, b);
        s.Ltheta = sat.boxSum(SAT_LTHETA, b);
        s.Lphi = sat.boxSum(SAT_LPHI, b);
        s.rgb[0] = sat.boxSum(SAT_R, b);
        s.rgb[1] = sat.boxSum(SAT_G, b);
        s.rgb[2] = sat.boxSum(SAT_B, b);
        s.Ld = {sat.boxSum(SAT_LX, b), sat.boxSum(SAT_LY, b), sat.boxSum(SAT_LZ, b)};
        s.solidAngle = double((rows[size_t(b.y1)] - rows[size_t(b.y0)]) * b.width());
        out.push_back(makeLight(s, b, W, H, centroid, noise));
    }
    return out;
}

std::vector<Light> computeLightsBruteForce(const EnvMap& map, const std::vector<Box>& regions, Centroid centroid,
                                           Weighting weighting) {
    const int W = map.width, H = map.height;
    const WeightTables t = pixelWeightTables(W, H, weighting);
    std::vector<Light> out;
    out.reserve(regions.size());
    double w[SAT_CHANNEL_COUNT];
    for (const Box& b : regions) {
        if (b.empty() || b.x0 < 0 || b.y0 < 0 || b.x1 > W || b.y1 > H)
            throw std::logic_error("computeLightsBruteForce: region outside the map");
        long double acc[SAT_CHANNEL_COUNT] = {}, sa = 0;
        for (int v = b.y0; v < b.y1; ++v) {
            for (int u = b.x0; u < b.x1; ++u) {
                pixelWeights(t, map.pixel(u, v), u, v, w);
                for (int c = 0; c < SAT_CHANNEL_COUNT; ++c) acc[c] += w[c];
            }
            sa += (long double)t.solidAngle[size_t(v)] * b.width();
        }
        RegionSums s;
        s.L = double(acc[SAT_L]);
        s.Ltheta = double(acc[SAT_LTHETA]);
        s.Lphi = double(acc[SAT_LPHI]);
        s.rgb[0] = double(acc[SAT_R]);
        s.rgb[1] = double(acc[SAT_G]);
        s.rgb[2] = double(acc[SAT_B]);
        s.Ld = {double(acc[SAT_LX]), double(acc[SAT_LY]), double(acc[SAT_LZ])};
        s.solidAngle = double(sa);
        out.push_back(makeLight(s, b, W, H, centroid, 0.0));
    }
    return out;
}

void mapIntegral(const EnvMap& map, Weighting weighting, double rgb[3]) {
    const WeightTables t = pixelWeightTables(map.width, map.height, weighting);
    long double acc[3] = {};
    for (int v = 0; v < map.height; ++v)
        for (int u = 0; u < map.width; ++u) {
            const float* p = map.pixel(u, v);
            for (int c = 0; c < 3; ++c) acc[c] += (long double)(double(p[c]) * t.solidAngle[size_t(v)]);
        }
    for (int c = 0; c < 3; ++c) rgb[c] = double(acc[c]);
}

}  // namespace envlight
