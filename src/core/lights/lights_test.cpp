// Lights from regions: energy conservation, SAT vs brute force, centroid behaviour at the
// seam and the poles, degenerate maps.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

#include "core/lights/cuts.h"
#include "core/io/envmap_io.h"
#include "core/frame.h"
#include "core/lights/light_test_util.h"
#include "core/lights/lights.h"
#include "core/lights/sat.h"
#include "core/sky.h"

namespace envlight {
namespace {

std::vector<Light> lightsFor(const EnvMap& map, Method m, Split s, int n, Centroid c = Centroid::Sphere,
                             Weighting w = Weighting::Exact) {
    const SummedAreaTable sat = buildSatReference(map, kAllChannels, w);
    PartitionOptions o;
    o.method = m;
    o.split = s;
    o.count = n;
    return computeLights(sat, partitionMap(sat, o).leaves, c);
}

// atan2 form: acos of a dot product near 1 resolves only ~1.5e-8 rad.
double angleBetween(const glm::dvec3& a, const glm::dvec3& b) {
    const glm::dvec3 c = glm::cross(a, b);
    return std::atan2(std::sqrt(glm::dot(c, c)), glm::dot(a, b));
}

TEST(Lights, totalEnergyEqualsTheMapIntegral) {
    const std::vector<EnvMap> maps = {makeDefaultSky(256, 128), testutil::spottyMap(61, 29, 5)};
    for (const EnvMap& map : maps)
        for (Weighting w : {Weighting::Exact, Weighting::Report}) {
            double ref[3];
            mapIntegral(map, w, ref);
            for (Method m : {Method::MedianCut, Method::Variance})
                for (Split s : {Split::Dfs, Split::Greedy})
                    for (int n : {1, 16, 256})
                        for (Centroid c : {Centroid::Sphere, Centroid::ThetaPhi}) {
                            double sum[3] = {0, 0, 0};
                            for (const Light& l : lightsFor(map, m, s, n, c, w))
                                for (int ch = 0; ch < 3; ++ch) sum[ch] += l.rgb[ch];
                            for (int ch = 0; ch < 3; ++ch)
                                EXPECT_NEAR(sum[ch] / ref[ch], 1.0, 1e-9) << methodName(m) << " " << splitName(s) << " n=" << n;
                        }
        }
}

TEST(Lights, solidAnglesAddUpToTheSphere) {
    const EnvMap map = makeDefaultSky(256, 128);
    double total = 0;
    for (const Light& l : lightsFor(map, Method::Variance, Split::Greedy, 100)) total += l.solidAngle;
    EXPECT_NEAR(total, 4 * kPi, 1e-12);
}

TEST(Lights, satLightsEqualBruteForceLights) {
    const std::vector<EnvMap> maps = {makeDefaultSky(256, 128), testutil::spottyMap(40, 20, 8), testutil::blackMap(8, 4)};
    for (const EnvMap& map : maps)
        for (Weighting w : {Weighting::Exact, Weighting::Report})
            for (Centroid c : {Centroid::Sphere, Centroid::ThetaPhi}) {
                const SummedAreaTable sat = buildSatReference(map, kAllChannels, w);
                PartitionOptions o;
                o.method = Method::Variance;
                o.split = Split::Greedy;
                o.count = 64;
                const std::vector<Box> regions = partitionMap(sat, o).leaves;
                const auto fast = computeLights(sat, regions, c);
                const auto slow = computeLightsBruteForce(map, regions, c, w);
                ASSERT_EQ(fast.size(), slow.size());
                const double scale = std::max(1e-300, sat.total(SAT_L));
                for (size_t i = 0; i < fast.size(); ++i) {
                    const Light &a = fast[i], &b = slow[i];
                    EXPECT_EQ(a.region, b.region);
                    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(a.rgb[ch], b.rgb[ch], 1e-11 * scale);
                    EXPECT_NEAR(a.luminance, b.luminance, 1e-11 * scale);
                    EXPECT_NEAR(a.solidAngle, b.solidAngle, 1e-14);
                    // Directions agree up to the tables' rounding relative to the light's own
                    // energy; dim lights in a bright map are the worst case.
                    const double tol = 1e-9 + 1e-11 * scale / std::max(a.luminance, 1e-300);
                    EXPECT_LT(angleBetween(a.direction, b.direction), tol) << "light " << i;
                    EXPECT_NEAR(glm::dot(a.direction, a.direction), 1.0, 1e-14);
                    EXPECT_EQ(a.thetaMin, b.thetaMin);
                    EXPECT_EQ(a.phiMax, b.phiMax);
                }
            }
}

TEST(Lights, singleHotPixelGivesOneLightAtItsDirectionWithAllItsEnergy) {
    const int W = 64, H = 32, u = 41, v = 9;
    const EnvMap map = testutil::hotPixelMap(W, H, u, v);
    const glm::dvec3 d = directionFromThetaPhi(pixelTheta(v, H), pixelPhi(u, W));
    double ref[3];
    mapIntegral(map, Weighting::Exact, ref);
    for (Method m : {Method::MedianCut, Method::Variance})
        for (Split s : {Split::Dfs, Split::Greedy})
            for (int n : {1, 8})
                for (Centroid c : {Centroid::Sphere, Centroid::ThetaPhi}) {
                    int lit = 0;
                    for (const Light& l : lightsFor(map, m, s, n, c)) {
                        if (l.luminance == 0) continue;
                        ++lit;
                        EXPECT_LT(angleBetween(l.direction, d), 1e-12) << methodName(m) << " n=" << n;
                        for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(l.rgb[ch], ref[ch], 1e-12 * ref[ch]);
                    }
                    EXPECT_EQ(lit, 1);
                }
}

// The report's bug: the mean of phi across the seam. Pixels at u = 0 and u = W-1 sit either
// side of phi = 0 (-Z); their (theta, phi) mean is phi = pi, i.e. +Z, the opposite side.
TEST(Lights, sphereCentroidIsSeamSafeAndThetaPhiMeanIsNot) {
    const int W = 128, H = 64, v = H / 2;
    EnvMap map = testutil::hotPixelMap(W, H, 0, v);
    map.pixel(W - 1, v)[0] = 1000, map.pixel(W - 1, v)[1] = 500, map.pixel(W - 1, v)[2] = 250;
    const std::vector<Light> sphere = lightsFor(map, Method::MedianCut, Split::Dfs, 1, Centroid::Sphere);
    const std::vector<Light> tp = lightsFor(map, Method::MedianCut, Split::Dfs, 1, Centroid::ThetaPhi);
    ASSERT_EQ(sphere.size(), 1u);
    const double theta = pixelTheta(v, H);  // half a pixel below the equator
    // The chord midpoint of the two pixel directions: phi = 0 (~ -Z).
    const glm::dvec3 seam = directionFromThetaPhi(theta, pixelPhi(0, W)) + directionFromThetaPhi(theta, pixelPhi(W - 1, W));
    EXPECT_LT(angleBetween(sphere[0].direction, seam), 1e-12);
    EXPECT_LT(std::min(sphere[0].phi, kTwoPi - sphere[0].phi), 1e-12);
    EXPECT_TRUE(sphere[0].phi >= 0 && sphere[0].phi < kTwoPi) << sphere[0].phi;
    EXPECT_LT(sphere[0].direction.z, -0.999);
    // The (theta, phi) mean points the opposite way, at ~ +Z.
    EXPECT_LT(angleBetween(tp[0].direction, directionFromThetaPhi(theta, kPi)), 1e-9);
    EXPECT_GT(tp[0].direction.z, 0.999);
}

TEST(Lights, energyAtThePoleGivesLightsNearUp) {
    const int W = 128, H = 64;
    EnvMap map = testutil::blackMap(W, H);
    for (int u = 0; u < W; ++u) map.pixel(u, 0)[0] = map.pixel(u, 0)[1] = map.pixel(u, 0)[2] = 1.0f + float(u % 7);
    for (Method m : {Method::MedianCut, Method::Variance})
        for (int n : {1, 4, 16})
            for (Centroid c : {Centroid::Sphere, Centroid::ThetaPhi})
                for (const Light& l : lightsFor(map, m, Split::Greedy, n, c)) {
                    if (l.luminance == 0) continue;
                    // No further from +Y than the top row's centres (theta = pi / (2H)).
                    EXPECT_LE(angleBetween(l.direction, {0, 1, 0}), kPi / (2 * H) + 1e-12) << methodName(m) << " n=" << n;
                }
}

TEST(Lights, wholeSphereOfAConstantMapFallsBackToTheThetaPhiMean) {
    const EnvMap map = testutil::constantMap(64, 32, 1.0f);
    const std::vector<Light> l = lightsFor(map, Method::MedianCut, Split::Dfs, 1);
    ASSERT_EQ(l.size(), 1u);
    // sum L d is 0 up to rounding; the fallback is the (theta, phi) mean (pi/2, pi) = +Z.
    EXPECT_LT(angleBetween(l[0].direction, {0, 0, 1}), 1e-9);
    EXPECT_NEAR(l[0].solidAngle, 4 * kPi, 1e-12);
}

TEST(Lights, constantMapGivesNearEqualPowerSpreadOverTheSphere) {
    const EnvMap map = testutil::constantMap(256, 128, 1.0f);
    const std::vector<Light> ls = lightsFor(map, Method::MedianCut, Split::Dfs, 64);
    ASSERT_EQ(ls.size(), 64u);
    double lo = 1e300, hi = 0, total = 0;
    glm::dvec3 resultant{0, 0, 0};
    for (const Light& l : ls) {
        lo = std::min(lo, l.luminance);
        hi = std::max(hi, l.luminance);
        total += l.luminance;
        resultant += l.luminance * l.direction;
    }
    // Each cut is balanced to within one pixel strip of its region. At 64 lights a region
    // is ~512 pixels, a strip ~16-32 of them, so six levels of cuts leave a few percent.
    EXPECT_LT(hi / lo, 1.1) << lo << " .. " << hi;
    // Spread: the power-weighted mean direction nearly cancels (it would be 1 for lights
    // bunched together).
    EXPECT_LT(std::sqrt(glm::dot(resultant, resultant)) / total, 0.01);
}

TEST(Lights, allBlackMapGivesZeroLightsAtGeometricCentres) {
    const EnvMap map = testutil::blackMap(32, 16);
    for (Split s : {Split::Dfs, Split::Greedy}) {
        const std::vector<Light> ls = lightsFor(map, Method::Variance, s, 8);
        ASSERT_EQ(ls.size(), 8u);
        for (const Light& l : ls) {
            EXPECT_EQ(l.rgb[0] + l.rgb[1] + l.rgb[2], 0.0);
            EXPECT_TRUE(std::isfinite(l.direction.x) && std::isfinite(l.direction.y) && std::isfinite(l.direction.z));
            const glm::dvec3 centre = directionFromThetaPhi(0.5 * (l.thetaMin + l.thetaMax), 0.5 * (l.phiMin + l.phiMax));
            EXPECT_LT(angleBetween(l.direction, centre), 1e-12);
        }
    }
}

TEST(Lights, boundsAndAnglesDescribeTheRegion) {
    const EnvMap map = makeDefaultSky(128, 64);
    for (const Light& l : lightsFor(map, Method::Variance, Split::Dfs, 16)) {
        EXPECT_DOUBLE_EQ(l.thetaMin, kPi * l.region.y0 / 64);
        EXPECT_DOUBLE_EQ(l.phiMax, kTwoPi * l.region.x1 / 128);
        double t, p;
        thetaPhiFromDirection(l.direction, t, p);
        if (p >= kTwoPi) p = 0;
        EXPECT_DOUBLE_EQ(l.theta, t);
        EXPECT_DOUBLE_EQ(l.phi, p);
        // An energy centroid lies inside its region (the region is convex in theta and in
        // phi away from the seam; the sphere centroid can leave the theta range only by the
        // chord effect, which is small for small regions).
        if (l.region.x0 > 0 && l.region.x1 < 128) {
            EXPECT_TRUE(l.phi >= l.phiMin - 1e-9 && l.phi <= l.phiMax + 1e-9);
        }
    }
}

// The four test maps (1024x512 EXR): tiling, energy, and SAT == brute force on real content.
TEST(Lights, realMapsConserveEnergyAndTile) {
    for (const char* name : {"city", "forest", "interior", "studio"}) {
        const EnvMap map = loadEnvMap(std::string(ENVLIGHT_TEST_DATA) + "/" + name + ".exr").map;
        ASSERT_EQ(map.width, 1024);
        ASSERT_EQ(map.height, 512);
        const SummedAreaTable sat = buildSatFast(map);
        double ref[3];
        mapIntegral(map, Weighting::Exact, ref);
        for (Method m : {Method::MedianCut, Method::Variance})
            for (Split s : {Split::Dfs, Split::Greedy}) {
                const Partition p = partitionMap(sat, testutil::partitionOptions(m, s, 256));
                EXPECT_TRUE(testutil::tilesExactly(p.leaves, map.width, map.height)) << name;
                if (s == Split::Greedy) {
                    EXPECT_EQ(p.produced(), 256);
                }
                const std::vector<Light> ls = computeLights(sat, p.leaves);
                double sum[3] = {0, 0, 0};
                for (const Light& l : ls)
                    for (int c = 0; c < 3; ++c) sum[c] += l.rgb[c];
                for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c] / ref[c], 1.0, 1e-9) << name << " " << methodName(m);
                if (m == Method::Variance && s == Split::Greedy) {
                    const std::vector<Light> slow = computeLightsBruteForce(map, p.leaves);
                    for (size_t i = 0; i < ls.size(); ++i) {
                        EXPECT_LT(angleBetween(ls[i].direction, slow[i].direction), 1e-9 + 1e-11 * sat.total(SAT_L) / ls[i].luminance);
                        EXPECT_NEAR(ls[i].rgb[0], slow[i].rgb[0], 1e-11 * ref[0]);
                    }
                }
            }
    }
}

TEST(Lights, missingChannelsAreRejected) {
    const SummedAreaTable sat = buildSatReference(testutil::randomMap(8, 4, 1), kCutChannels);
    EXPECT_THROW(computeLights(sat, {Box{0, 0, 8, 4}}), std::logic_error);
    const SummedAreaTable full = buildSatReference(testutil::randomMap(8, 4, 1));
    EXPECT_THROW(computeLights(full, {Box{0, 0, 9, 4}}), std::logic_error);
}

}  // namespace
}  // namespace envlight
