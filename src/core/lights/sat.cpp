#include "core/lights/sat.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

#include "core/frame.h"

namespace envlight {

const char* channelName(int c) {
    static const char* names[SAT_CHANNEL_COUNT] = {"L", "L*theta", "L*theta^2", "L*phi", "L*phi^2", "R",
                                                   "G", "B",       "L*x",       "L*y",   "L*z"};
    return (c >= 0 && c < SAT_CHANNEL_COUNT) ? names[c] : "?";
}

ChannelMask satScanBasis(ChannelMask channels) {
    constexpr ChannelMask luma = (1u << SAT_L) | (1u << SAT_LTHETA) | (1u << SAT_LTHETA2) | (1u << SAT_LY);
    constexpr ChannelMask rgb = (1u << SAT_R) | (1u << SAT_G) | (1u << SAT_B);
    channels &= kAllChannels;
    ChannelMask scan = channels & ~luma;
    if ((channels & luma) && (channels & rgb) != rgb) scan |= 1u << SAT_L;
    return scan;
}

void SummedAreaTable::recordDerivation(ChannelMask group, ChannelMask scanned) {
    const ChannelMask d = group & channels_ & ~scanned;
    derived_ |= d;
    if (!((scanned >> SAT_L) & 1u)) derivedFromRgb_ |= d;
}

namespace {
// Along one axis of n pixels: the centred angle (angle(i, n) - centre), its square, its sine
// and cosine (of the uncentred angle), in the same operations the shaders use.
void axisTables(int n, double (*angle)(double, int), double centre, std::vector<double>& centred,
                std::vector<double>& squared, std::vector<double>& sine, std::vector<double>& cosine) {
    centred.resize(size_t(n));
    squared.resize(size_t(n));
    sine.resize(size_t(n));
    cosine.resize(size_t(n));
    for (int i = 0; i < n; ++i) {
        const double a = angle(i, n);
        centred[size_t(i)] = a - centre;
        squared[size_t(i)] = centred[size_t(i)] * centred[size_t(i)];
        sine[size_t(i)] = std::sin(a);
        cosine[size_t(i)] = std::cos(a);
    }
}
}  // namespace

WeightTables pixelWeightTables(int width, int height, Weighting weighting) {
    WeightTables t;
    t.width = width;
    t.height = height;
    t.solidAngle.resize(height);
    for (int v = 0; v < height; ++v)
        t.solidAngle[v] = weighting == Weighting::Exact ? pixelSolidAngleExact(v, width, height)
                                                        : pixelSolidAngleReport(v, width, height);
    axisTables(height, pixelTheta, 0.5 * kPi, t.theta, t.theta2, t.sinTheta, t.cosTheta);
    axisTables(width, pixelPhi, kPi, t.phi, t.phi2, t.sinPhi, t.cosPhi);
    return t;
}

void pixelWeights(const WeightTables& t, const float* rgb, int u, int v, double out[SAT_CHANNEL_COUNT]) {
    const double dw = t.solidAngle[v];
    const double r = double(rgb[0]) * dw, g = double(rgb[1]) * dw, b = double(rgb[2]) * dw;
    // Y(rgb * dOmega) rather than Y(rgb) * dOmega: the same in exact arithmetic, and it keeps
    // the shader's operation sequence short. Mirrored in shaders/sat_common.glsl.
    const double L = 0.2126 * r + 0.7152 * g + 0.0722 * b;
    out[SAT_L] = L;
    out[SAT_LTHETA] = L * t.theta[v];
    out[SAT_LTHETA2] = L * t.theta2[v];
    out[SAT_LPHI] = L * t.phi[u];
    out[SAT_LPHI2] = L * t.phi2[u];
    out[SAT_R] = r;
    out[SAT_G] = g;
    out[SAT_B] = b;
    out[SAT_LX] = L * (t.sinPhi[u] * t.sinTheta[v]);
    out[SAT_LY] = L * t.cosTheta[v];
    out[SAT_LZ] = L * -(t.cosPhi[u] * t.sinTheta[v]);
}

SummedAreaTable::SummedAreaTable(int width, int height, ChannelMask channels, Weighting weighting)
    : width_(width), height_(height), channels_(channels & kAllChannels), weighting_(weighting) {
    if (width <= 0 || height <= 0) throw std::logic_error("SAT of an empty map");
    for (int c = 0; c < SAT_CHANNEL_COUNT; ++c)
        if (has(c)) planes_[c].assign(size_t(width) * size_t(height), 0.0);
}

double SummedAreaTable::boxSum(int c, const Box& b) const {
    if (b.empty()) return 0.0;
    const int x0 = b.x0 - 1, y0 = b.y0 - 1, x1 = b.x1 - 1, y1 = b.y1 - 1;
    double s = at(c, x1, y1);
    if (x0 >= 0) s -= at(c, x0, y1);
    if (y0 >= 0) s -= at(c, x1, y0);
    if (x0 >= 0 && y0 >= 0) s += at(c, x0, y0);
    return s;
}

int64_t SummedAreaTable::pathLength() const {
    // Reference and threaded build: (W-1) row additions + (H-1) column additions. GPU (chunks of
    // C = SAT_CHUNK columns, each lane taking SAT_LANE_COLUMNS of them, bands of B =
    // SAT_BAND_ROWS rows): the longest path is that of a weight in a band above the entry's,
    // through its band column sum (B), the lane's sum over its columns (2), the chunk's sum of
    // those (8), the chunk offsets along the band (W/C), the in-chunk prefix (C), the band offsets
    // down the column (H/B), then B rows of the running sum in the entry's band, + 2:
    // W/C + H/B + 2B + C + 12; the path within the entry's band, through a row's chunk sum (10),
    // the chunk offsets along the row (W/C) and the in-chunk scan (8 per column group, plus the
    // groups' totals), is shorter. Derived channels add 8 (sat.h). W + H + 2B + C + 20 covers all
    // of them.
    return int64_t(width_) + int64_t(height_) + 2 * SAT_BAND_ROWS + SAT_CHUNK + 20;
}

double SummedAreaTable::boxSumErrorBound(int c) const {
    const double u = std::ldexp(1.0, -53);
    const double n = double(pathLength());
    const double gamma = n * u / (1.0 - n * u);
    return (4.0 * gamma + 3.0 * u) * magnitude_[c];
}

void computeMagnitudes(const EnvMap& map, SummedAreaTable& sat) {
    const WeightTables t = pixelWeightTables(map.width, map.height, sat.weighting());
    std::array<double, SAT_CHANNEL_COUNT> acc{};
    double w[SAT_CHANNEL_COUNT];
    const ChannelMask derived = sat.derived(), fromRgb = sat.derivedFromRgb();
    for (int v = 0; v < map.height; ++v) {
        // Derived channels: |f(v)| times the magnitude of the L terms they come from.
        const double f[SAT_CHANNEL_COUNT] = {1.0, std::fabs(t.theta[v]), t.theta2[v], 0, 0, 0, 0, 0, 0,
                                             std::fabs(t.cosTheta[v]), 0};
        for (int u = 0; u < map.width; ++u) {
            pixelWeights(t, map.pixel(u, v), u, v, w);
            const double mRgb = 0.2126 * std::fabs(w[SAT_R]) + 0.7152 * std::fabs(w[SAT_G]) + 0.0722 * std::fabs(w[SAT_B]);
            const double mL = std::fabs(w[SAT_L]);
            for (int c = 0; c < SAT_CHANNEL_COUNT; ++c)
                acc[c] += !((derived >> c) & 1u) ? std::fabs(w[c]) : f[c] * (((fromRgb >> c) & 1u) ? mRgb : mL);
        }
    }
    // The accumulation itself rounds (and so do the products of a derived magnitude); inflate
    // by its own relative bound so the result is an upper bound on the exact sum.
    const double n = double(map.pixelCount()) + 8.0;
    const double inflate = 1.0 + 2.0 * n * std::ldexp(1.0, -53);
    for (int c = 0; c < SAT_CHANNEL_COUNT; ++c)
        if (sat.has(c)) sat.setMagnitude(c, acc[c] * inflate);
}

static void checkMap(const EnvMap& map) {
    if (map.width <= 0 || map.height <= 0 || map.rgb.size() != map.pixelCount() * 3)
        throw std::logic_error("SAT of an empty or inconsistent map");
}

SummedAreaTable buildSatReference(const EnvMap& map, ChannelMask channels, Weighting weighting) {
    checkMap(map);
    SummedAreaTable sat(map.width, map.height, channels, weighting);
    const WeightTables t = pixelWeightTables(map.width, map.height, weighting);
    const int W = map.width, H = map.height;
    double w[SAT_CHANNEL_COUNT];
    std::array<double, SAT_CHANNEL_COUNT> row{};
    for (int v = 0; v < H; ++v) {
        row.fill(0.0);
        for (int u = 0; u < W; ++u) {
            pixelWeights(t, map.pixel(u, v), u, v, w);
            const size_t i = size_t(v) * W + u;
            for (int c = 0; c < SAT_CHANNEL_COUNT; ++c) {
                if (!sat.has(c)) continue;
                row[c] += w[c];
                sat.plane(c)[i] = row[c] + (v > 0 ? sat.plane(c)[i - W] : 0.0);
            }
        }
    }
    computeMagnitudes(map, sat);
    return sat;
}

SummedAreaTable buildSatFast(const EnvMap& map, ChannelMask channels, Weighting weighting, int threads) {
    checkMap(map);
    SummedAreaTable sat(map.width, map.height, channels, weighting);
    const WeightTables t = pixelWeightTables(map.width, map.height, weighting);
    const int W = map.width, H = map.height;
    if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::min(threads, H);
    int present[SAT_CHANNEL_COUNT], np = 0;
    for (int c = 0; c < SAT_CHANNEL_COUNT; ++c)
        if (sat.has(c)) present[np++] = c;

    // Pass 1, rows in parallel: row prefix sums, plus each row's |w| sums for the error bound.
    // Pass 2, column strips in parallel: add the row above. Each thread walks a strip of columns
    // down the whole map, so the "row above" is in cache and the writes stream.
    std::vector<std::array<double, SAT_CHANNEL_COUNT>> absRows(H);
    auto rowPass = [&](int v0, int v1) {
        double w[SAT_CHANNEL_COUNT];
        for (int v = v0; v < v1; ++v) {
            double acc[SAT_CHANNEL_COUNT] = {};
            std::array<double, SAT_CHANNEL_COUNT> absAcc{};
            double* out[SAT_CHANNEL_COUNT];
            for (int k = 0; k < np; ++k) out[k] = sat.plane(present[k]) + size_t(v) * W;
            for (int u = 0; u < W; ++u) {
                pixelWeights(t, map.pixel(u, v), u, v, w);
                for (int k = 0; k < np; ++k) {
                    acc[k] += w[present[k]];
                    absAcc[present[k]] += std::fabs(w[present[k]]);
                    out[k][u] = acc[k];
                }
            }
            absRows[v] = absAcc;
        }
    };
    auto colPass = [&](int x0, int x1) {
        for (int k = 0; k < np; ++k) {
            double* p = sat.plane(present[k]);
            for (int v = 1; v < H; ++v) {
                double* cur = p + size_t(v) * W;
                const double* above = cur - W;
                for (int x = x0; x < x1; ++x) cur[x] += above[x];
            }
        }
    };
    std::vector<std::thread> pool;
    for (int i = 0; i < threads; ++i)
        pool.emplace_back(rowPass, int(int64_t(H) * i / threads), int(int64_t(H) * (i + 1) / threads));
    for (auto& th : pool) th.join();
    pool.clear();
    const int colThreads = std::min(threads, W);
    for (int i = 0; i < colThreads; ++i)
        pool.emplace_back(colPass, int(int64_t(W) * i / colThreads), int(int64_t(W) * (i + 1) / colThreads));
    for (auto& th : pool) th.join();

    const double inflate = 1.0 + 2.0 * double(map.pixelCount()) * std::ldexp(1.0, -53);
    for (int k = 0; k < np; ++k) {
        double s = 0;
        for (int v = 0; v < H; ++v) s += absRows[v][present[k]];
        sat.setMagnitude(present[k], s * inflate);
    }
    return sat;
}

BoxMoments boxMoments(const SummedAreaTable& sat, const Box& b) {
    BoxMoments m;
    const double E = sat.boxSum(SAT_L, b);
    m.energy = E;
    if (!(E > 0.0)) {
        m.energy = std::max(0.0, E);
        // Zero energy: the centroid is the box centre, the variance 0. No NaN.
        m.thetaMean = kPi * (0.5 * (b.y0 + b.y1)) / sat.height();
        m.phiMean = kTwoPi * (0.5 * (b.x0 + b.x1)) / sat.width();
        return m;
    }
    const double t1 = sat.boxSum(SAT_LTHETA, b), t2 = sat.boxSum(SAT_LTHETA2, b);
    const double p1 = sat.boxSum(SAT_LPHI, b), p2 = sat.boxSum(SAT_LPHI2, b);
    // sum L (x - m)^2 = sum L x^2 - (sum L x)^2 / sum L; rounding can push it below 0.
    const double vt = t2 - t1 * t1 / E, vp = p2 - p1 * p1 / E;
    m.variance = std::max(0.0, vt) + std::max(0.0, vp);
    m.thetaMean = t1 / E + 0.5 * kPi;
    m.phiMean = p1 / E + kPi;
    return m;
}

double boxVarianceErrorBound(const SummedAreaTable& sat, const Box& b) {
    const double E = sat.boxSum(SAT_L, b);
    const double e0 = sat.boxSumErrorBound(SAT_L);
    double bound = 0;
    const int ch[2][2] = {{SAT_LTHETA, SAT_LTHETA2}, {SAT_LPHI, SAT_LPHI2}};
    for (const auto& c : ch) {
        const double e1 = sat.boxSumErrorBound(c[0]), e2 = sat.boxSumErrorBound(c[1]);
        if (!(E > e0)) {
            // Energy indistinguishable from zero: V is in [0, P2] and P2 <= pi^2 E-ish; bound by
            // the magnitude the second-moment table can carry.
            bound += e2 + kPi * kPi * (e0 + std::fabs(E));
            continue;
        }
        // P1~^2/E~ - P1^2/E = (2 m d1 + d1^2/E - m^2 d0) * E / (E + d0), exactly.
        const double m = std::fabs(sat.boxSum(c[0], b) / E);
        bound += e2 + (2.0 * m * e1 + e1 * e1 / E + m * m * e0) * E / (E - e0);
    }
    return bound;
}

}  // namespace envlight
