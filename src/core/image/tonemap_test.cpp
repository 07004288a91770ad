// The table-driven display tone map must agree bit for bit with the per-pixel definition, and,
// for ACES, with core/image/filmic.h's toneMapFilmic (what `envlight render` writes).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/image/filmic.h"
#include "core/image/tonemap.h"

namespace envlight {
namespace {

std::vector<float> probeValues() {
    std::vector<float> v = {0.0f, -0.0f, -1.0f, 1e-30f, std::numeric_limits<float>::denorm_min(),
                            std::numeric_limits<float>::min(), 0.18f, 0.5f, 1.0f, 2.0f, 10.0f, 1e6f, 3e38f,
                            std::numeric_limits<float>::quiet_NaN()};
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> logv(-12.0, 8.0);
    for (int i = 0; i < 200000; ++i) v.push_back(float(std::exp2(logv(rng))));
    return v;
}

TEST(ToneMap, TableMatchesDefinitionForEveryCurveAndExposure) {
    const std::vector<float> values = probeValues();
    for (ToneCurve curve : {ToneCurve::Aces, ToneCurve::Clamp})
        for (double ev : {-6.5, -1.0, 0.0, 0.37, 3.0, 12.0}) {
            const DisplayToneMap tm(ev, curve);
            int mismatches = 0;
            for (float x : values)
                if (tm.level(x) != DisplayToneMap::reference(double(x), ev, curve)) ++mismatches;
            EXPECT_EQ(mismatches, 0) << toneCurveName(curve) << " ev " << ev;
        }
}

TEST(ToneMap, ThresholdNeighboursAreExact) {
    // Values straddling each level boundary: the float just below and at/above the boundary.
    const double ev = 1.25;
    const DisplayToneMap tm(ev, ToneCurve::Aces);
    for (float x = 1e-4f; x < 20.0f; x *= 1.001f) {
        const float below = std::nextafter(x, 0.0f);
        EXPECT_EQ(tm.level(x), DisplayToneMap::reference(x, ev, ToneCurve::Aces));
        EXPECT_EQ(tm.level(below), DisplayToneMap::reference(below, ev, ToneCurve::Aces));
    }
}

TEST(ToneMap, AcesIsToneMapFilmic) {
    EnvMap img;
    img.width = 64;
    img.height = 32;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> logv(-10.0, 6.0);
    for (size_t k = 0; k < img.pixelCount() * 3; ++k) img.rgb.push_back(float(std::exp2(logv(rng))));
    img.rgb[5] = 0.0f;
    img.rgb[7] = -2.0f;
    for (double ev : {-2.0, 0.0, 1.5}) {
        const Rgb8Image want = toneMapFilmic(img, ev);
        const std::vector<uint8_t> got = toneMapRgba8(img, ev, ToneCurve::Aces);
        ASSERT_EQ(got.size(), img.pixelCount() * 4);
        for (size_t k = 0; k < img.pixelCount(); ++k) {
            for (int c = 0; c < 3; ++c) ASSERT_EQ(got[4 * k + size_t(c)], want.pixels[3 * k + size_t(c)]) << k;
            ASSERT_EQ(got[4 * k + 3], 255);
        }
    }
}

TEST(ToneMap, ClampCurveClipsAtOne) {
    const DisplayToneMap tm(0.0, ToneCurve::Clamp);
    EXPECT_EQ(tm.level(1.0f), 255);
    EXPECT_EQ(tm.level(7.0f), 255);
    EXPECT_EQ(tm.level(0.0f), 0);
    EXPECT_EQ(tm.level(std::numeric_limits<float>::infinity()), 255);
    EXPECT_EQ(tm.level(std::numeric_limits<float>::quiet_NaN()), 0);
    EXPECT_EQ(tm.level(0.3f), std::lround(255.0 * srgbEncode(double(0.3f))));
}

}  // namespace
}  // namespace envlight
