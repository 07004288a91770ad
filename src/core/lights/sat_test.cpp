// SummedAreaTable tests in the style of pbrt-v4: every box of small random maps against a
// brute-force sum, sizes including 1xN and Nx1; furnace (constant map) totals in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/frame.h"
#include "core/lights/light_test_util.h"
#include "core/lights/sat.h"
#include "core/sky.h"

namespace envlight {
namespace {

EnvMap randomMap(int w, int h, uint32_t seed, float scale = 1.0f) {
    EnvMap m;
    m.width = w;
    m.height = h;
    m.rgb.resize(size_t(w) * h * 3);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(0.0f, scale);
    for (float& x : m.rgb) x = d(rng);
    return m;
}

EnvMap constantMap(int w, int h, float value) {
    EnvMap m;
    m.width = w;
    m.height = h;
    m.rgb.assign(size_t(w) * h * 3, value);
    return m;
}

// Brute-force box sum in long double, straight from the per-pixel weights.
long double bruteSum(const EnvMap& m, const WeightTables& t, int c, const Box& b) {
    long double s = 0;
    double w[SAT_CHANNEL_COUNT];
    for (int v = b.y0; v < b.y1; ++v)
        for (int u = b.x0; u < b.x1; ++u) {
            pixelWeights(t, m.pixel(u, v), u, v, w);
            s += w[c];
        }
    return s;
}

void expectEveryBoxMatchesBruteForce(const EnvMap& m, const SummedAreaTable& sat) {
    const WeightTables t = pixelWeightTables(m.width, m.height, sat.weighting());
    for (int c = 0; c < SAT_CHANNEL_COUNT; ++c) {
        const double bound = sat.boxSumErrorBound(c);
        for (int y0 = 0; y0 < m.height; ++y0)
            for (int y1 = y0 + 1; y1 <= m.height; ++y1)
                for (int x0 = 0; x0 < m.width; ++x0)
                    for (int x1 = x0 + 1; x1 <= m.width; ++x1) {
                        const Box b{x0, y0, x1, y1};
                        const double exact = double(bruteSum(m, t, c, b));
                        ASSERT_NEAR(sat.boxSum(c, b), exact, bound)
                            << channelName(c) << " box " << x0 << "," << y0 << "-" << x1 << "," << y1;
                    }
    }
}

TEST(SummedAreaTable, referenceMatchesBruteForceOnEveryBoxOfRandomSizes) {
    std::mt19937 rng(7);
    const int sizes[][2] = {{1, 1}, {2, 1}, {1, 2}, {1, 13}, {17, 1}, {5, 3}, {8, 4}, {9, 7}, {12, 12}};
    for (const auto& s : sizes) {
        const EnvMap m = randomMap(s[0], s[1], rng());
        expectEveryBoxMatchesBruteForce(m, buildSatReference(m));
    }
    for (int i = 0; i < 4; ++i) {
        const int w = 1 + int(rng() % 14), h = 1 + int(rng() % 9);
        const EnvMap m = randomMap(w, h, rng(), 100.0f);
        expectEveryBoxMatchesBruteForce(m, buildSatReference(m));
    }
}

TEST(SummedAreaTable, fastBuildMatchesBruteForceOnEveryBoxWithManyThreads) {
    std::mt19937 rng(11);
    const int sizes[][2] = {{1, 9}, {9, 1}, {6, 5}, {11, 3}};
    for (const auto& s : sizes) {
        const EnvMap m = randomMap(s[0], s[1], rng());
        // More threads than rows or columns must still work.
        expectEveryBoxMatchesBruteForce(m, buildSatFast(m, kAllChannels, Weighting::Exact, 16));
    }
}

TEST(SummedAreaTable, fastBuildAgreesWithReferenceOnSkyWithinBound) {
    const EnvMap m = makeDefaultSky(512, 256);
    const SummedAreaTable ref = buildSatReference(m);
    const SummedAreaTable fast = buildSatFast(m, kAllChannels, Weighting::Exact, 3);
    std::mt19937 rng(3);
    for (int i = 0; i < 20000; ++i) {
        int x0 = int(rng() % 512), x1 = int(rng() % 512), y0 = int(rng() % 256), y1 = int(rng() % 256);
        if (x0 > x1) std::swap(x0, x1);
        if (y0 > y1) std::swap(y0, y1);
        const Box b{x0, y0, x1 + 1, y1 + 1};
        for (int c = 0; c < SAT_CHANNEL_COUNT; ++c)
            ASSERT_NEAR(fast.boxSum(c, b), ref.boxSum(c, b), ref.boxSumErrorBound(c) + fast.boxSumErrorBound(c));
    }
}

TEST(SummedAreaTable, constantMapFurnaceTotalsAreAnalytic) {
    // Radiance 1 everywhere: sum of exact solid angles = 4 pi; sum L x = sum L z = 0 and
    // sum L y = 0 by symmetry; sum L theta' = 0 (centred, symmetric).
    // Variance of phi over the sphere: pixel centres phi_u - pi are a symmetric grid of W values,
    // so sum_u (phi_u - pi)^2 / W = (pi^2/3)(1 - 1/W^2); theta: sum_v dOmega_v (theta_v - pi/2)^2,
    // which for H -> inf tends to integral (theta - pi/2)^2 sin(theta) dtheta * 2pi = 2pi(pi^2/2 - 4).
    for (int H : {64, 512}) {
        const int W = 2 * H;
        const EnvMap m = constantMap(W, H, 1.0f);
        const SummedAreaTable sat = buildSatReference(m);
        EXPECT_NEAR(sat.total(SAT_L), 4.0 * kPi, 1e-12);
        EXPECT_NEAR(sat.total(SAT_R), 4.0 * kPi, 1e-12);
        EXPECT_NEAR(sat.total(SAT_LX), 0.0, 1e-12);
        EXPECT_NEAR(sat.total(SAT_LY), 0.0, 1e-12);
        EXPECT_NEAR(sat.total(SAT_LZ), 0.0, 1e-12);
        EXPECT_NEAR(sat.total(SAT_LTHETA), 0.0, 1e-12);
        EXPECT_NEAR(sat.total(SAT_LPHI), 0.0, 1e-12);
        const double phiVar = 4.0 * kPi * (kPi * kPi / 3.0) * (1.0 - 1.0 / (double(W) * W));
        EXPECT_NEAR(sat.total(SAT_LPHI2), phiVar, 1e-10);
        // Midpoint rule on (theta - pi/2)^2 against exact band solid angles: O(1/H^2) error.
        const double thetaVar = kTwoPi * (kPi * kPi / 2.0 - 4.0);
        EXPECT_NEAR(sat.total(SAT_LTHETA2), thetaVar, 20.0 / (double(H) * H));
        const BoxMoments whole = boxMoments(sat, Box{0, 0, W, H});
        EXPECT_NEAR(whole.thetaMean, kPi / 2, 1e-12);
        EXPECT_NEAR(whole.phiMean, kPi, 1e-12);
        EXPECT_NEAR(whole.variance, phiVar + thetaVar, 20.0 / (double(H) * H));
    }
}

TEST(SummedAreaTable, reportWeightingIsSinThetaMidpointRule) {
    const EnvMap m = constantMap(256, 128, 1.0f);
    const SummedAreaTable sat = buildSatReference(m, kAllChannels, Weighting::Report);
    // Midpoint rule of the integral of sin(theta): 4 pi (1 + O(1/H^2)), but not exactly 4 pi.
    EXPECT_NEAR(sat.total(SAT_L), 4.0 * kPi, 4.0 * kPi * 1e-4);
    EXPECT_NE(sat.total(SAT_L), 4.0 * kPi);
}

TEST(SummedAreaTable, singleHotPixelHasZeroVarianceAndItsOwnCentroid) {
    EnvMap m = constantMap(32, 16, 0.0f);
    float* p = m.pixel(5, 11);
    p[0] = p[1] = p[2] = 1000.0f;
    const SummedAreaTable sat = buildSatReference(m);
    const BoxMoments whole = boxMoments(sat, Box{0, 0, 32, 16});
    EXPECT_NEAR(whole.thetaMean, pixelTheta(11, 16), 1e-12);
    EXPECT_NEAR(whole.phiMean, pixelPhi(5, 32), 1e-12);
    EXPECT_NEAR(whole.variance, 0.0, boxVarianceErrorBound(sat, Box{0, 0, 32, 16}));
    EXPECT_DOUBLE_EQ(whole.energy, 1000.0 * pixelSolidAngleExact(11, 32, 16));
}

// boxMoments' one-pass algebra (per angle P2 - P1^2 / E, from the tables) against a two-pass
// sum over the box's pixels in long double, on random boxes of random maps with hot pixels
// (a dynamic range of 10^4). The cut costs (cuts.cpp) are these moments of the two halves, so
// this is what ties Cuts.chosenCutsEqualBruteForceOverAllCandidates to the pixels.
// Bounds: the energy within the table's boxSumErrorBound e0; a mean m = P1 / E within
// (e1 + |m| e0) / (E - e0) with |m| <= pi (the perturbation of a ratio, as in
// boxVarianceErrorBound); the variance within boxVarianceErrorBound.
TEST(SummedAreaTable, boxMomentsEqualTwoPassSumsOverTheBoxsPixels) {
    std::mt19937 rng(11);
    for (int trial = 0; trial < 40; ++trial) {
        const int w = 2 + int(rng() % 30), h = 1 + int(rng() % 16);
        EnvMap m = randomMap(w, h, rng(), 1.0f);
        for (int k = 0; k < 3; ++k) {
            float* p = m.pixel(int(rng() % uint32_t(w)), int(rng() % uint32_t(h)));
            p[0] = p[1] = p[2] = 1e4f;
        }
        const SummedAreaTable sat = buildSatReference(m);
        const WeightTables t = pixelWeightTables(w, h, sat.weighting());
        const int x0 = int(rng() % uint32_t(w)), y0 = int(rng() % uint32_t(h));
        const Box b{x0, y0, x0 + 1 + int(rng() % uint32_t(w - x0)), y0 + 1 + int(rng() % uint32_t(h - y0))};
        long double E = 0, T = 0, P = 0;
        double wt[SAT_CHANNEL_COUNT];
        for (int v = b.y0; v < b.y1; ++v)
            for (int u = b.x0; u < b.x1; ++u) {
                pixelWeights(t, m.pixel(u, v), u, v, wt);
                E += wt[SAT_L];
                T += wt[SAT_L] * (long double)pixelTheta(v, h);
                P += wt[SAT_L] * (long double)pixelPhi(u, w);
            }
        const long double tc = T / E, pc = P / E;
        long double V = 0;
        for (int v = b.y0; v < b.y1; ++v)
            for (int u = b.x0; u < b.x1; ++u) {
                pixelWeights(t, m.pixel(u, v), u, v, wt);
                const long double dt = pixelTheta(v, h) - tc, dp = pixelPhi(u, w) - pc;
                V += wt[SAT_L] * (dt * dt + dp * dp);
            }
        const BoxMoments mo = boxMoments(sat, b);
        const double e0 = sat.boxSumErrorBound(SAT_L);
        EXPECT_NEAR(mo.energy, double(E), e0) << testutil::boxString(b);
        EXPECT_NEAR(mo.thetaMean, double(tc), (sat.boxSumErrorBound(SAT_LTHETA) + kPi * e0) / (double(E) - e0)) << testutil::boxString(b);
        EXPECT_NEAR(mo.phiMean, double(pc), (sat.boxSumErrorBound(SAT_LPHI) + kPi * e0) / (double(E) - e0)) << testutil::boxString(b);
        EXPECT_NEAR(mo.variance, double(V), boxVarianceErrorBound(sat, b)) << testutil::boxString(b);
    }
}

TEST(SummedAreaTable, allBlackMapGivesZeroEverywhereAndNoNaN) {
    const EnvMap m = constantMap(16, 8, 0.0f);
    const SummedAreaTable sat = buildSatReference(m);
    const BoxMoments mo = boxMoments(sat, Box{3, 2, 9, 7});
    EXPECT_EQ(mo.energy, 0.0);
    EXPECT_EQ(mo.variance, 0.0);
    EXPECT_FALSE(std::isnan(mo.thetaMean));
    EXPECT_FALSE(std::isnan(mo.phiMean));
}

TEST(SummedAreaTable, nonTwoToOneAspectRatiosKeepTotalSolidAngle) {
    for (auto [w, h] : {std::pair{100, 7}, std::pair{3, 40}, std::pair{1, 1}, std::pair{2, 1}}) {
        const SummedAreaTable sat = buildSatReference(constantMap(w, h, 1.0f));
        EXPECT_NEAR(sat.total(SAT_L), 4.0 * kPi, 1e-12) << w << "x" << h;
    }
}

TEST(SummedAreaTable, errorBoundIsTightEnoughToBeUseful) {
    // The bound must be small compared with the values it guards (else every test passes).
    const EnvMap m = makeDefaultSky(1024, 512);
    const SummedAreaTable sat = buildSatReference(m);
    EXPECT_LT(sat.boxSumErrorBound(SAT_L), 1e-11 * sat.total(SAT_L));
    EXPECT_GT(sat.boxSumErrorBound(SAT_L), 0.0);
}

}  // namespace
}  // namespace envlight
