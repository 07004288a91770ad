// GPU SAT against the double CPU reference: random maps of awkward sizes, the default sky, the
// real maps, and the 8192x4096 precision case with a 5e4 sun.
#include "gpu/lights/sat_gpu.h"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <bit>
#include <random>
#include <vector>

#include "core/frame.h"
#include "core/sky.h"
#include "gpu/vk/test_context.h"

namespace envlight::gpu {
namespace {

EnvMap randomMap(int w, int h, uint32_t seed) {
    EnvMap m;
    m.width = w;
    m.height = h;
    m.rgb.resize(size_t(w) * h * 3);
    std::mt19937 rng(seed);
    std::exponential_distribution<float> d(1.0f);
    for (float& x : m.rgb) x = d(rng);
    return m;
}

// Both tables carry rounding error; each is bounded by boxSumErrorBound, so the difference is
// bounded by the sum.
void expectBoxesAgree(const SummedAreaTable& gpu, const SummedAreaTable& ref, int samples, uint32_t seed) {
    std::mt19937 rng(seed);
    const int W = ref.width(), H = ref.height();
    for (int i = 0; i < samples; ++i) {
        // Box sizes spread over every scale: log-uniform widths and heights.
        const int bw = std::max(1, int(std::exp2(std::uniform_real_distribution<double>(0, std::log2(W))(rng))));
        const int bh = std::max(1, int(std::exp2(std::uniform_real_distribution<double>(0, std::log2(H))(rng))));
        const int x0 = int(rng() % uint32_t(W - bw + 1)), y0 = int(rng() % uint32_t(H - bh + 1));
        const Box b{x0, y0, x0 + bw, y0 + bh};
        for (int c = 0; c < SAT_CHANNEL_COUNT; ++c) {
            if (!gpu.has(c) || !ref.has(c)) continue;
            const double tol = gpu.boxSumErrorBound(c) + ref.boxSumErrorBound(c);
            ASSERT_NEAR(gpu.boxSum(c, b), ref.boxSum(c, b), tol)
                << channelName(c) << " box (" << b.x0 << "," << b.y0 << ")-(" << b.x1 << "," << b.y1 << ") of " << W
                << "x" << H;
        }
    }
}

class GpuSat : public GpuTest {};

// Random maps of the given sizes, all channels: every entry (the entries are boxes anchored at
// the origin) and random boxes agree with the reference within the bounds.
void expectEveryEntryAgrees(GpuSatBuilder& builder, const std::vector<std::pair<int, int>>& sizes, uint32_t seed) {
    for (const auto& [w, h] : sizes) {
        const EnvMap m = randomMap(w, h, seed++);
        const SummedAreaTable gpu = builder.build(m, kAllChannels, Weighting::Exact);
        const SummedAreaTable ref = buildSatReference(m);
        for (int c = 0; c < SAT_CHANNEL_COUNT; ++c)
            for (int y = 0; y < m.height; ++y)
                for (int x = 0; x < m.width; ++x)
                    ASSERT_NEAR(gpu.at(c, x, y), ref.at(c, x, y), gpu.boxSumErrorBound(c) + ref.boxSumErrorBound(c))
                        << channelName(c) << " at " << x << "," << y << " of " << w << "x" << h;
        expectBoxesAgree(gpu, ref, 300, seed);
    }
}

TEST_F(GpuSat, matchesReferenceOnRandomMapsOfAwkwardSizes) {
    GpuSatBuilder builder(ctx());
    // Odd widths (rows padded for lanePixels' words; 301 over two workgroups), even ones that end
    // a lane's 4 columns early (38, 130), several workgroups (300, 301, 1000), several bands (129, 257).
    expectEveryEntryAgrees(builder,
                           {{1, 1}, {2, 1}, {1, 7}, {13, 1}, {7, 5}, {38, 9}, {64, 32}, {65, 129}, {130, 3}, {300, 257},
                            {301, 130}, {1000, 3}},
                           1);
}

// The shuffle path that devices with wider subgroups take, run on this device's subgroups.
TEST_F(GpuSat, shuffleScanPathMatchesReference) {
    GpuSatBuilder builder(ctx(), GpuSatBuilder::ScanPath::Shuffles);
    expectEveryEntryAgrees(builder, {{1, 1}, {13, 1}, {38, 9}, {65, 129}, {130, 3}, {300, 257}}, 41);
}

// Which channels the GPU build derives, and that the tables say so (their bounds depend on it).
TEST_F(GpuSat, derivesLumaChannelsFromTheScansOfOthers) {
    constexpr ChannelMask luma = (1u << SAT_L) | (1u << SAT_LTHETA) | (1u << SAT_LTHETA2) | (1u << SAT_LY);
    constexpr ChannelMask rgb = (1u << SAT_R) | (1u << SAT_G) | (1u << SAT_B);
    EXPECT_EQ(satScanBasis(kAllChannels), kAllChannels & ~luma);  // 7 scans for 11 channels
    EXPECT_EQ(std::popcount(satScanBasis(kAllChannels)), 7);
    EXPECT_EQ(satScanBasis(kCutChannels), (1u << SAT_L) | (1u << SAT_LPHI) | (1u << SAT_LPHI2));
    EXPECT_EQ(satScanBasis(1u << SAT_LY), 1u << SAT_L);
    EXPECT_EQ(satScanBasis(rgb | (1u << SAT_L)), rgb);
    GpuSatBuilder builder(ctx());
    const EnvMap m = makeDefaultSky(64, 32);
    const SummedAreaTable all = builder.build(m, kAllChannels, Weighting::Exact);
    EXPECT_EQ(all.derived(), luma);
    EXPECT_EQ(all.derivedFromRgb(), luma);
    const SummedAreaTable cut = builder.build(m, kCutChannels, Weighting::Exact);
    EXPECT_EQ(cut.derived(), (1u << SAT_LTHETA) | (1u << SAT_LTHETA2));
    EXPECT_EQ(cut.derivedFromRgb(), 0u);
    EXPECT_EQ(buildSatReference(m).derived(), 0u);
}

// Where L cancels (r > 0 with g < 0 so that 0.2126 r + 0.7152 g is about 0), the derived L,
// 0.2126 sum r + 0.7152 sum g + 0.0722 sum b, rounds relative to the magnitudes of r, g, b, not
// of L: the bound must use the derived magnitude. Shown non-vacuous: the errors exceed what a
// bound on sum |w_L| would allow, and stay within the derived one.
TEST_F(GpuSat, derivedLumaStaysWithinItsBoundWhereLumaCancels) {
    EnvMap m;
    m.width = 512;
    m.height = 256;
    m.rgb.resize(m.pixelCount() * 3);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> d(1.0f, 2.0f);
    for (size_t i = 0; i < m.pixelCount(); ++i) {
        const float r = d(rng);
        m.rgb[3 * i] = r, m.rgb[3 * i + 1] = -r * float(0.2126 / 0.7152), m.rgb[3 * i + 2] = 0.0f;
    }
    GpuSatBuilder builder(ctx());
    const SummedAreaTable gpu = builder.build(m, kAllChannels, Weighting::Exact);
    const SummedAreaTable ref = buildSatReference(m);
    ASSERT_TRUE(gpu.derived() & (1u << SAT_L));
    const double u = std::ldexp(1.0, -53), n = double(gpu.pathLength());
    const double lumaOnly = (4.0 * n * u / (1.0 - n * u) + 3.0 * u) * ref.magnitude(SAT_L);
    double worst = 0, worstOverBound = 0;
    for (int y = 0; y < m.height; y += 7)
        for (int x = 0; x < m.width; x += 5) {
            const double e = std::fabs(gpu.at(SAT_L, x, y) - ref.at(SAT_L, x, y));
            worst = std::max(worst, e);
            worstOverBound = std::max(worstOverBound, e / (gpu.boxSumErrorBound(SAT_L) + ref.boxSumErrorBound(SAT_L)));
        }
    EXPECT_GT(worst, 2.0 * lumaOnly);
    EXPECT_LE(worstOverBound, 1.0);
    expectBoxesAgree(gpu, ref, 2000, 6);
}

TEST_F(GpuSat, reportWeightingMatchesReference) {
    GpuSatBuilder builder(ctx());
    const EnvMap m = makeDefaultSky(256, 128);
    const SummedAreaTable gpu = builder.build(m, kCutChannels, Weighting::Report);
    const SummedAreaTable ref = buildSatReference(m, kCutChannels, Weighting::Report);
    expectBoxesAgree(gpu, ref, 2000, 5);
}

TEST_F(GpuSat, channelSubsetBuildsOnlyThoseChannels) {
    GpuSatBuilder builder(ctx());
    const EnvMap m = makeDefaultSky(128, 64);
    const SummedAreaTable gpu = builder.build(m, kCutChannels, Weighting::Exact);
    EXPECT_TRUE(gpu.has(SAT_LPHI2));
    EXPECT_FALSE(gpu.has(SAT_R));
    expectBoxesAgree(gpu, buildSatReference(m, kCutChannels), 1000, 9);
}

TEST_F(GpuSat, constantMapTotalIsFourPi) {
    GpuSatBuilder builder(ctx());
    EnvMap m;
    m.width = 512;
    m.height = 256;
    m.rgb.assign(m.pixelCount() * 3, 1.0f);
    const SummedAreaTable gpu = builder.build(m, kAllChannels, Weighting::Exact);
    EXPECT_NEAR(gpu.total(SAT_L), 4.0 * kPi, 1e-11);
    EXPECT_NEAR(gpu.total(SAT_LY), 0.0, 1e-11);
}

TEST_F(GpuSat, timingIsReportedFromTimestamps) {
    GpuSatBuilder builder(ctx());
    GpuSatTiming t;
    builder.build(makeDefaultSky(256, 128), kAllChannels, Weighting::Exact, &t);
    EXPECT_GE(t.groups, 1);
    if (ctx().timestamps) {
        EXPECT_GT(t.kernelMs, 0.0);
    }
    EXPECT_GE(t.wallMs, t.kernelMs);
}

// The precision case of the issue: 8192x4096, a 5e4 sun. Region sums of boxes of every size
// and the variances agree with the double reference within the derived bounds. The largest
// map a lavapipe heap takes: the 5 cut channels are built in one group (1.3 GB).
TEST_F(GpuSat, largeMapWithBrightSunAgreesWithReferenceForBoxesOfEverySize) {
    GpuSatBuilder builder(ctx());
    SkyParams sky;
    sky.sunRadiance = 5.0e4f;
    const EnvMap m = makeDefaultSky(8192, 4096, sky);
    const SummedAreaTable ref = buildSatFast(m, kCutChannels);
    const SummedAreaTable gpu = builder.build(m, kCutChannels, Weighting::Exact);
    expectBoxesAgree(gpu, ref, 20000, 77);
    // Small boxes far from the origin, where a float32 table fails: against exact sums.
    const WeightTables wt = pixelWeightTables(m.width, m.height, Weighting::Exact);
    std::vector<float> f32(m.pixelCount());  // a float32 SAT of L, to show what the design avoids
    {
        double w[SAT_CHANNEL_COUNT];
        for (int y = 0; y < m.height; ++y) {
            float row = 0;
            for (int x = 0; x < m.width; ++x) {
                pixelWeights(wt, m.pixel(x, y), x, y, w);
                row += float(w[SAT_L]);
                f32[size_t(y) * m.width + x] = row + (y ? f32[size_t(y - 1) * m.width + x] : 0.0f);
            }
        }
    }
    auto f32Box = [&](const Box& b) {
        auto at = [&](int x, int y) { return (x < 0 || y < 0) ? 0.0 : double(f32[size_t(y) * m.width + x]); };
        return at(b.x1 - 1, b.y1 - 1) - at(b.x0 - 1, b.y1 - 1) - at(b.x1 - 1, b.y0 - 1) + at(b.x0 - 1, b.y0 - 1);
    };
    std::mt19937 rng(78);
    std::vector<double> relGpu, relF32;
    for (int i = 0; i < 2000; ++i) {
        const int x0 = 8192 - 64 + int(rng() % 62), y0 = 2048 + int(rng() % 1024);
        const Box b{x0, y0, x0 + 2, y0 + 2};
        long double E = 0, T1 = 0, T2 = 0, P1 = 0, P2 = 0;
        double w[SAT_CHANNEL_COUNT];
        for (int y = b.y0; y < b.y1; ++y)
            for (int x = b.x0; x < b.x1; ++x) {
                pixelWeights(wt, m.pixel(x, y), x, y, w);
                E += w[SAT_L], T1 += w[SAT_LTHETA], T2 += w[SAT_LTHETA2], P1 += w[SAT_LPHI], P2 += w[SAT_LPHI2];
            }
        const double exactVar = double(T2 - T1 * T1 / E + P2 - P1 * P1 / E);
        const BoxMoments g = boxMoments(gpu, b);
        ASSERT_NEAR(g.energy, double(E), gpu.boxSumErrorBound(SAT_L));
        ASSERT_NEAR(g.variance, exactVar, boxVarianceErrorBound(gpu, b));
        // Non-vacuous: the bound is a small fraction of what it guards.
        ASSERT_LT(gpu.boxSumErrorBound(SAT_L), 0.05 * double(E));
        relGpu.push_back(std::fabs(g.energy - double(E)) / double(E));
        relF32.push_back(std::fabs(f32Box(b) - double(E)) / double(E));
    }
    std::nth_element(relGpu.begin(), relGpu.begin() + relGpu.size() / 2, relGpu.end());
    std::nth_element(relF32.begin(), relF32.begin() + relF32.size() / 2, relF32.end());
    const double medGpu = relGpu[relGpu.size() / 2], medF32 = relF32[relF32.size() / 2];
    EXPECT_LT(medGpu, 1e-4);
    EXPECT_GT(medF32, 1e-2);  // the failure the double design exists to avoid
}

// The precision case for the channels derived through L = 0.2126 r + 0.7152 g + 0.0722 b: the
// same map, built as L, R, G, B, L y (L is derived from the R, G, B scans; L y from that L, or
// from a scanned L where the heap splits L y into a group of its own).
TEST_F(GpuSat, largeMapWithBrightSunDerivedChannelsAgreeWithReference) {
    GpuSatBuilder builder(ctx());
    SkyParams sky;
    sky.sunRadiance = 5.0e4f;
    const EnvMap m = makeDefaultSky(8192, 4096, sky);
    const ChannelMask mask = (1u << SAT_L) | (1u << SAT_R) | (1u << SAT_G) | (1u << SAT_B) | (1u << SAT_LY);
    const SummedAreaTable gpu = builder.build(m, mask, Weighting::Exact);
    ASSERT_TRUE(gpu.derivedFromRgb() & (1u << SAT_L));
    ASSERT_TRUE(gpu.derived() & (1u << SAT_LY));
    const SummedAreaTable ref = buildSatFast(m, mask);
    expectBoxesAgree(gpu, ref, 20000, 79);
    // Non-vacuous: for the sun's box the bound is a small fraction of the sum it guards.
    const Box whole{0, 0, m.width, m.height};
    EXPECT_LT(gpu.boxSumErrorBound(SAT_L), 1e-9 * gpu.boxSum(SAT_L, whole));
}

}  // namespace
}  // namespace envlight::gpu
