// Summed-area tables of the per-pixel weights that the cut algorithms and the lights need.
//
// The CPU reference is plain double precision (pbrt-v4 SummedAreaTable style); buildSatFast is
// the multi-threaded CPU build that is also the fallback when no GPU build is possible. Both
// produce identical per-pixel weights (pixelWeightTables() is the single source of truth, the
// GPU kernel reads the same tables), so the builds differ only in summation order.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/envmap.h"
#include "shared/sat_layout.h"

namespace envlight {

enum class Weighting {
    Exact,   // exact pixel solid angle (default)
    Report,  // sin(theta) * dtheta * dphi, as in the report, for comparison
};

using ChannelMask = uint32_t;
constexpr ChannelMask kAllChannels = (1u << SAT_CHANNEL_COUNT) - 1;
// What the cut algorithms read (energy and the four moments).
constexpr ChannelMask kCutChannels =
    (1u << SAT_L) | (1u << SAT_LTHETA) | (1u << SAT_LTHETA2) | (1u << SAT_LPHI) | (1u << SAT_LPHI2);
constexpr ChannelMask kLightChannels = (1u << SAT_R) | (1u << SAT_G) | (1u << SAT_B) | (1u << SAT_LX) |
                                       (1u << SAT_LY) | (1u << SAT_LZ) | (1u << SAT_L);
const char* channelName(int channel);

// The channels a build of `channels` scans along rows; the row prefixes of the others are
// derived from theirs. Within a row theta is constant and L is linear in (r, g, b), so
//   sum L = 0.2126 sum r + 0.7152 sum g + 0.0722 sum b   (when R, G and B are built),
//   sum L theta' = theta' sum L, sum L theta'^2 = theta'^2 sum L, sum L y = cos(theta) sum L.
// So L is scanned only when some of R, G, B are missing, and L theta', L theta'^2, L y never:
// all eleven channels take 7 scans. The GPU build uses this; the CPU builds scan every channel.
ChannelMask satScanBasis(ChannelMask channels);

// Per-row and per-column factors from which every weight is a product. Computed once in
// double on the host; the GPU kernel multiplies the same numbers in the same order.
struct WeightTables {
    int width = 0, height = 0;
    std::vector<double> solidAngle;  // per row
    std::vector<double> theta;       // per row, centred: theta - pi/2
    std::vector<double> theta2;      // per row, (theta - pi/2)^2
    std::vector<double> sinTheta;    // per row
    std::vector<double> cosTheta;    // per row
    std::vector<double> phi;         // per column, centred: phi - pi
    std::vector<double> phi2;        // per column
    std::vector<double> sinPhi;      // per column
    std::vector<double> cosPhi;      // per column
};
WeightTables pixelWeightTables(int width, int height, Weighting weighting);

// All SAT_CHANNEL_COUNT weights of pixel (u, v). The expression order here is mirrored in
// shaders/sat_common.glsl; change both together.
void pixelWeights(const WeightTables& t, const float* rgb, int u, int v, double out[SAT_CHANNEL_COUNT]);

// Half-open pixel rectangle [x0, x1) x [y0, y1).
struct Box {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
    bool empty() const { return x1 <= x0 || y1 <= y0; }
    int64_t area() const { return empty() ? 0 : int64_t(width()) * height(); }
    bool operator==(const Box&) const = default;
};

// Inclusive SAT per channel: S_c(x, y) = sum of weight c over [0..x] x [0..y]; planar,
// row-major W*H doubles per present channel.
class SummedAreaTable {
public:
    SummedAreaTable() = default;
    SummedAreaTable(int width, int height, ChannelMask channels, Weighting weighting);

    int width() const { return width_; }
    int height() const { return height_; }
    ChannelMask channels() const { return channels_; }
    Weighting weighting() const { return weighting_; }
    bool has(int c) const { return (channels_ >> c) & 1u; }

    double at(int c, int x, int y) const { return planes_[c][size_t(y) * size_t(width_) + size_t(x)]; }
    double* plane(int c) { return planes_[c].data(); }
    const double* plane(int c) const { return planes_[c].data(); }

    // O(1): four lookups. An empty box sums to 0.
    double boxSum(int c, const Box& b) const;
    // The whole map's total of channel c (the last entry).
    double total(int c) const { return at(c, width_ - 1, height_ - 1); }

    // Rounding-error bound (absolute) of boxSum(c, b) for a table built by any of our
    // builders, against the exact sum of the weights pixelWeights() computes. Derivation
    // (Higham, recursive summation): every weight reaches a table entry through at most
    // n = pathLength() rounded operations, so |S~ - S| <= gamma_n * M(x, y) with
    // gamma_n = n*u/(1 - n*u), u = 2^-53, and M the prefix sum of |w|. A box combines four
    // entries, each bounded by M(W-1, H-1) = magnitude(c), plus three more roundings. So
    //   |err| <= (4 gamma_n + 3u) * magnitude(c).
    // A derived channel (see satScanBasis) is a product of the scanned sums, not a sum of its own
    // weights: with L from (r, g, b), P_L = fl(0.2126 P_r + 0.7152 P_g + 0.0722 P_b) carries
    // 3 roundings on top of the scans' and the reference's per-pixel L carries 3, so
    // |P_L - sum w_L| <= (gamma_{m+3} + gamma_3) sum m_px <= gamma_{m+6} sum m_px with
    // m_px = 0.2126|r| + 0.7152|g| + 0.0722|b| (rgb times dOmega) and m the scans' path; a
    // product by f(v) in {theta', theta'^2, cos theta} adds one rounding on each side, so
    // gamma_{m+8} |f(v)| sum m_px. The same form as above, with magnitude(c) = sum |f(v)| m_px
    // (or sum |f(v)| |w_L| where L itself is scanned) and 8 more operations in pathLength().
    double boxSumErrorBound(int c) const;
    // Rounded operations behind any one entry in the worst build order we use (see sat.cpp).
    int64_t pathLength() const;
    // Sum over all pixels of |w_c| (equals total() for the non-negative channels), or for a
    // derived channel the magnitude of the terms it was derived from (above).
    double magnitude(int c) const { return magnitude_[c]; }
    void setMagnitude(int c, double v) { magnitude_[c] = v; }
    // Channels whose row prefixes the build derived (GPU build; 0 for the CPU builds), and
    // those of them derived through an L from (r, g, b). Recorded per channel group built with
    // `scanned` (satScanBasis), before computeMagnitudes, which then computes their magnitudes.
    ChannelMask derived() const { return derived_; }
    ChannelMask derivedFromRgb() const { return derivedFromRgb_; }
    void recordDerivation(ChannelMask group, ChannelMask scanned);

private:
    int width_ = 0, height_ = 0;
    ChannelMask channels_ = 0;
    Weighting weighting_ = Weighting::Exact;
    std::array<std::vector<double>, SAT_CHANNEL_COUNT> planes_;
    std::array<double, SAT_CHANNEL_COUNT> magnitude_{};
    ChannelMask derived_ = 0, derivedFromRgb_ = 0;
};

// Plain, single-threaded double build: row prefix then column prefix. The reference.
SummedAreaTable buildSatReference(const EnvMap& map, ChannelMask channels = kAllChannels,
                                  Weighting weighting = Weighting::Exact);
// Multi-threaded build (threads = 0: hardware concurrency), same result up to rounding.
SummedAreaTable buildSatFast(const EnvMap& map, ChannelMask channels = kAllChannels,
                             Weighting weighting = Weighting::Exact, int threads = 0);
// Fills magnitude() for every present channel (one pass over the map).
void computeMagnitudes(const EnvMap& map, SummedAreaTable& sat);

// Energy-weighted moments of a box, from the five cut channels.
struct BoxMoments {
    double energy = 0;        // sum L
    double thetaMean = 0;     // centroid theta (uncentred, radians), 0 when energy == 0
    double phiMean = 0;       // centroid phi (uncentred)
    double variance = 0;      // sum L ((phi-phi_c)^2 + (theta-theta_c)^2), >= 0
};
BoxMoments boxMoments(const SummedAreaTable& sat, const Box& b);
// Bound on |variance~ - variance| given the tables' boxSumErrorBound. Derivation: with
// V = P2 - P1^2/E per angle and table errors |di| <= ei, the computed
// P1~^2/E~ - P1^2/E = (2 m d1 + d1^2/E - m^2 d0) E/(E + d0), m = P1/E, so
// |dV| <= e2 + (2|m| e1 + e1^2/E + m^2 e0) E/(E - e0), summed over theta and phi.
double boxVarianceErrorBound(const SummedAreaTable& sat, const Box& b);

}  // namespace envlight
