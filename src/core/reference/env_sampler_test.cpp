#include "core/reference/env_sampler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/frame.h"
#include "core/lights/light_test_util.h"
#include "core/rng.h"

namespace envlight {
namespace {

EnvMap randomMap(int w, int h, uint32_t seed) {
    EnvMap m = testutil::constantMap(w, h, 0.0f);
    std::mt19937 g(seed);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    for (float& x : m.rgb) x = U(g) * U(g) * 10.0f;
    // A few black pixels: they must never be sampled.
    for (int i = 0; i < 5; ++i) {
        float* p = m.pixel(int(g() % uint32_t(w)), int(g() % uint32_t(h)));
        p[0] = p[1] = p[2] = 0.0f;
    }
    return m;
}

TEST(EnvSampler, sampleDirectionLiesInsideTheChosenPixelAndPdfIsLuminanceOverTotal) {
    const EnvMap map = randomMap(16, 8, 1);
    const EnvSampler s(map);
    Pcg32 rng(7, 0);
    for (int i = 0; i < 20000; ++i) {
        const EnvSample e = s.sample(rng.uniform(), rng.uniform());
        ASSERT_GT(e.pdf, 0.0);
        EXPECT_NEAR(glm::length(e.direction), 1.0, 1e-12);
        double theta, phi;
        thetaPhiFromDirection(e.direction, theta, phi);
        // Inside the pixel's spherical rectangle (up to rounding of acos/atan2).
        EXPECT_GE(theta, kPi * e.v / map.height - 1e-9);
        EXPECT_LE(theta, kPi * (e.v + 1) / map.height + 1e-9);
        EXPECT_GE(phi, kTwoPi * e.u / map.width - 1e-9);
        EXPECT_LE(phi, kTwoPi * (e.u + 1) / map.width + 1e-9);
        const float* p = map.pixel(e.u, e.v);
        EXPECT_DOUBLE_EQ(e.pdf, luminance(p[0], p[1], p[2]) / s.total());
        EXPECT_EQ(e.radiance.x, p[0]);
    }
}

TEST(EnvSampler, pixelFrequenciesMatchLuminanceTimesSolidAngleWithinFiveSigma) {
    const EnvMap map = randomMap(8, 4, 2);
    const EnvSampler s(map);
    const int N = 200000;
    std::vector<int> count(map.pixelCount(), 0);
    Pcg32 rng(3, 1);
    for (int i = 0; i < N; ++i) {
        const EnvSample e = s.sample(rng.uniform(), rng.uniform());
        ++count[size_t(e.v) * size_t(map.width) + size_t(e.u)];
    }
    for (int v = 0; v < map.height; ++v)
        for (int u = 0; u < map.width; ++u) {
            const float* p = map.pixel(u, v);
            const double P = luminance(p[0], p[1], p[2]) * pixelSolidAngleExact(v, map.width, map.height) / s.total();
            const int c = count[size_t(v) * size_t(map.width) + size_t(u)];
            if (P == 0) {
                EXPECT_EQ(c, 0) << "a black pixel was sampled";
                continue;
            }
            // Binomial(N, P): 5 standard deviations.
            EXPECT_NEAR(c, N * P, 5.0 * std::sqrt(N * P * (1 - P))) << u << "," << v;
        }
}

TEST(EnvSampler, densityIntegratesToOneOverTheSphere) {
    // sum over pixels of pdf * dOmega = sum Y dOmega / T = 1, evaluated through pdf(direction).
    const EnvMap map = randomMap(12, 6, 3);
    const EnvSampler s(map);
    double sum = 0;
    for (int v = 0; v < map.height; ++v)
        for (int u = 0; u < map.width; ++u)
            sum += s.pdf(directionFromThetaPhi(pixelTheta(v, map.height), pixelPhi(u, map.width))) *
                   pixelSolidAngleExact(v, map.width, map.height);
    EXPECT_NEAR(sum, 1.0, 1e-12);
}

TEST(EnvSampler, constantMapIsSampledUniformlyOverTheSphere) {
    // pdf = 1 / (4 pi) everywhere; and cos theta of the samples is uniform in [-1, 1]: its mean
    // is 0 and its second moment 1/3, each within 5 standard errors (sd 1/sqrt(3) and 2/sqrt(45)).
    const EnvMap map = testutil::constantMap(32, 16, 1.0f);
    const EnvSampler s(map);
    EXPECT_NEAR(s.total(), 4 * kPi, 1e-12);
    const int N = 100000;
    double m1 = 0, m2 = 0;
    Pcg32 rng(5, 2);
    for (int i = 0; i < N; ++i) {
        const EnvSample e = s.sample(rng.uniform(), rng.uniform());
        EXPECT_NEAR(e.pdf, 1.0 / (4 * kPi), 1e-15);
        m1 += e.direction.y;
        m2 += e.direction.y * e.direction.y;
    }
    m1 /= N, m2 /= N;
    EXPECT_NEAR(m1, 0.0, 5.0 / std::sqrt(3.0 * N));
    EXPECT_NEAR(m2, 1.0 / 3.0, 5.0 * 2.0 / std::sqrt(45.0 * N));
}

TEST(EnvSampler, blackMapHasNothingToSample) {
    const EnvMap map = testutil::blackMap(8, 4);
    const EnvSampler s(map);
    EXPECT_EQ(s.total(), 0.0);
    EXPECT_EQ(s.sample(0.5, 0.5).pdf, 0.0);
    EXPECT_EQ(s.pdf({0, 1, 0}), 0.0);
}

}  // namespace
}  // namespace envlight
