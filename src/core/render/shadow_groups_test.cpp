#include "core/render/shadow_groups.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include <glm/geometric.hpp>

namespace envlight {
namespace {

Light lightAt(const glm::dvec3& d, double lum) {
    Light L;
    L.direction = glm::normalize(d);
    L.luminance = lum;
    L.rgb[0] = L.rgb[1] = L.rgb[2] = lum;
    return L;
}

double objective(const std::vector<Light>& lights, const std::vector<ShadowGroup>& groups) {
    double e = 0;
    for (const ShadowGroup& g : groups)
        for (int i : g.members) {
            const double a = std::acos(std::clamp(glm::dot(lights[size_t(i)].direction, g.direction), -1.0, 1.0));
            e += lights[size_t(i)].luminance * a * a;
        }
    return e;
}

// Two disks of radius r at +-d about a direction: mean direction between them, and the
// disk-equivalent radius sqrt(2 d^2 + r^2) (RMS angle^2 about the mean d^2 + r^2 / 2); weights
// move the mean; a single source is itself; no sources or mismatched sizes are refused.
TEST(ShadowGroups, combinedSourcesSpreadOverTheirOffsetsAsWellAsTheirRadii) {
    const double d = 0.01, r = 0.004;
    const glm::dvec3 a = glm::normalize(glm::dvec3(std::sin(d), 0, std::cos(d))),
                     b = glm::normalize(glm::dvec3(-std::sin(d), 0, std::cos(d)));
    const CombinedSource c = combineSources({a, b}, {1.0, 1.0}, {r, r});
    EXPECT_NEAR(c.direction.x, 0.0, 1e-15);
    EXPECT_NEAR(c.direction.z, 1.0, 1e-15);
    EXPECT_NEAR(c.angularRadius, std::sqrt(2 * d * d + r * r), 1e-12);
    const CombinedSource w = combineSources({a, b}, {3.0, 1.0}, {r, r});
    EXPECT_NEAR(std::atan2(w.direction.x, w.direction.z), 0.5 * d, 1e-6);  // 3/4 of the way to a
    const CombinedSource one = combineSources({b}, {2.0}, {r});
    EXPECT_NEAR(glm::dot(one.direction, b), 1.0, 1e-15);
    EXPECT_NEAR(one.angularRadius, r, 1e-15);
    EXPECT_THROW(combineSources({}, {}, {}), std::logic_error);
    EXPECT_THROW(combineSources({a}, {1.0, 1.0}, {r}), std::logic_error);
}

TEST(ShadowGroups, upToTheLimitEveryLightIsItsOwnGroupInOrder) {
    std::vector<Light> lights = {lightAt({0, 1, 0}, 1), lightAt({1, 1, 0}, 2), lightAt({0, 1, 1}, 3)};
    const std::vector<ShadowGroup> g = groupLightsForShadows(lights, {0.1, 0.2, 0.3}, 3);
    ASSERT_EQ(g.size(), 3u);
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(g[size_t(i)].members, std::vector<int>{i});
        EXPECT_NEAR(glm::length(g[size_t(i)].direction - lights[size_t(i)].direction), 0.0, 1e-15);
        EXPECT_DOUBLE_EQ(g[size_t(i)].angularRadius, 0.1 * (i + 1));
    }
    EXPECT_THROW(groupLightsForShadows(lights, {}, 0), std::logic_error);
    EXPECT_THROW(groupLightsForShadows(lights, {0.1}, 2), std::logic_error);
}

TEST(ShadowGroups, tightClustersOfDirectionsBecomeOneGroupEachWithTheirEnergyWeightedMean) {
    // Three clusters of 10 lights within 0.02 rad of three far-apart axes; 3 groups.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> jitter(-0.01, 0.01);
    const glm::dvec3 axes[3] = {{0, 1, 0}, {1, 0.2, 0}, {0, 0.3, -1}};
    std::vector<Light> lights;
    for (int i = 0; i < 30; ++i) {
        const glm::dvec3 a = glm::normalize(axes[i % 3]);
        lights.push_back(lightAt(a + glm::dvec3(jitter(rng), jitter(rng), jitter(rng)), 1.0 + i));
    }
    const std::vector<ShadowGroup> g = groupLightsForShadows(lights, {}, 3);
    ASSERT_EQ(g.size(), 3u);
    std::vector<int> seen(lights.size(), 0);
    for (size_t k = 0; k < 3; ++k) {
        ASSERT_EQ(g[k].members.size(), 10u);
        glm::dvec3 mean(0.0);
        for (int i : g[k].members) {
            ++seen[size_t(i)];
            EXPECT_EQ(i % 3, g[k].members[0] % 3) << "a group mixes clusters";
            mean += lights[size_t(i)].luminance * lights[size_t(i)].direction;
        }
        EXPECT_NEAR(glm::length(glm::normalize(mean) - g[k].direction), 0.0, 1e-12);
        // Penumbra: sqrt(2) x the energy RMS angle, which jitter of +-0.01 per axis keeps small.
        EXPECT_GT(g[k].angularRadius, 0.0);
        EXPECT_LT(g[k].angularRadius, 0.05);
    }
    for (int s : seen) EXPECT_EQ(s, 1);
    EXPECT_EQ(g[0].members[0], 0);  // ordered by first member
}

TEST(ShadowGroups, manyRandomLightsFormAtMostKGroupsCoveringEveryLightAndBeatARoundRobinSplit) {
    std::mt19937 rng(11);
    std::normal_distribution<double> nd;
    std::exponential_distribution<double> ed(1.0);
    std::vector<Light> lights;
    std::vector<double> radii;
    for (int i = 0; i < 256; ++i) {
        lights.push_back(lightAt({nd(rng), std::abs(nd(rng)) + 0.1, nd(rng)}, ed(rng)));
        radii.push_back(0.05);
    }
    const std::vector<ShadowGroup> g = groupLightsForShadows(lights, radii, 64);
    ASSERT_LE(g.size(), 64u);
    ASSERT_GE(g.size(), 32u);
    std::vector<int> seen(lights.size(), 0);
    for (const ShadowGroup& x : g) {
        EXPECT_TRUE(std::is_sorted(x.members.begin(), x.members.end()));
        EXPECT_GE(x.angularRadius, 0.05 - 1e-12);  // never sharper than its members
        for (int i : x.members) ++seen[size_t(i)];
    }
    for (int s : seen) EXPECT_EQ(s, 1);
    // Against an arbitrary grouping with the same count (each group's mean as its direction).
    std::vector<ShadowGroup> rr(g.size());
    for (size_t i = 0; i < lights.size(); ++i) rr[i % rr.size()].members.push_back(int(i));
    for (ShadowGroup& x : rr) {
        glm::dvec3 m(0.0);
        for (int i : x.members) m += lights[size_t(i)].luminance * lights[size_t(i)].direction;
        x.direction = glm::normalize(m);
    }
    EXPECT_LT(objective(lights, g), 0.25 * objective(lights, rr));
    // Deterministic.
    const std::vector<ShadowGroup> again = groupLightsForShadows(lights, radii, 64);
    ASSERT_EQ(again.size(), g.size());
    for (size_t k = 0; k < g.size(); ++k) EXPECT_EQ(again[k].members, g[k].members);
}

// A sun cut into many pieces (median cut past 256 lights) among many dim sky lights: the sun
// carries most of the light, so borrowing one direction for all of it costs most of the image
// error (shadow_groups.h). Seeded by the energy squared it gets several maps, each holding a
// small part of its spread, however many more sky lights there are.
TEST(ShadowGroups, aBrightSunOfManyPiecesGetsSeveralMapsAmongManyDimSkyLights) {
    std::mt19937 rng(5);
    std::normal_distribution<double> nd;
    const glm::dvec3 sunDir = glm::normalize(glm::dvec3(0.3, 1.0, 0.2));
    const glm::dvec3 u = glm::normalize(glm::cross(sunDir, glm::dvec3(0, 0, 1))), v = glm::cross(sunDir, u);
    std::vector<Light> lights;
    const int sunPieces = 100;
    for (int i = 0; i < sunPieces; ++i)  // about 0.02 rad across, 100 x 40 = 4000
        lights.push_back(lightAt(sunDir + 0.01 * (nd(rng) * u + nd(rng) * v), 40.0));
    for (int i = 0; i < 400; ++i)  // 400 x 0.5 = 200
        lights.push_back(lightAt({nd(rng), std::abs(nd(rng)) + 0.1, nd(rng)}, 0.5));
    const std::vector<ShadowGroup> g = groupLightsForShadows(lights, {}, 32, ShadowGroupSeeding::EnergySquared);
    int sunGroups = 0;
    double spread = 0, own = 0;  // the sun's energy RMS angle about its maps, and about its mean
    for (const ShadowGroup& x : g) {
        bool holdsSun = false;
        for (int i : x.members)
            if (i < sunPieces) {
                holdsSun = true;
                const double a = std::acos(std::clamp(glm::dot(lights[size_t(i)].direction, x.direction), -1.0, 1.0));
                spread += a * a;
            }
        sunGroups += holdsSun;
    }
    for (int i = 0; i < sunPieces; ++i) {
        const double a = std::acos(std::clamp(glm::dot(lights[size_t(i)].direction, sunDir), -1.0, 1.0));
        own += a * a;
    }
    EXPECT_GE(sunGroups, 4);
    EXPECT_LT(std::sqrt(spread / sunPieces), 0.5 * std::sqrt(own / sunPieces));
}

}  // namespace
}  // namespace envlight
