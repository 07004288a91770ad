// The ground table (core/render/ground_lit.h): the parametrisation round-trips, texel centres hold
// the exact sums, and between them the bilinear lookup stays within the error the renderer
// accepts for the roughnesses it uses the table for (kGroundLitMinAlpha, gpu/raster/raster_impl.h).
#include "core/render/ground_lit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <glm/geometric.hpp>

namespace envlight {
namespace {

std::vector<GroundLitLight> randomLights(std::mt19937& rng, int n) {
    std::normal_distribution<double> g;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<GroundLitLight> out;
    for (int i = 0; i < n; ++i) {
        GroundLitLight L;
        L.direction = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
        L.rgb = glm::dvec3(u(rng), u(rng), u(rng));
        L.hiShare = u(rng) < 0.5 ? 0.0 : u(rng);
        out.push_back(L);
    }
    return out;
}

glm::dvec3 randomAbove(std::mt19937& rng, const glm::dvec3& n) {
    std::normal_distribution<double> g;
    glm::dvec3 v = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
    return glm::dot(v, n) < 0 ? v - 2.0 * glm::dot(v, n) * n : v;
}

TEST(GroundLit, directionsRoundTripThroughTheSquare) {
    const GroundLitTable t = buildGroundLitTable(ShadingParams{}, false, glm::normalize(glm::dvec3(0.2, 1, -0.3)), {}, 4);
    std::mt19937 rng(1);
    for (int k = 0; k < 1000; ++k) {
        const glm::dvec3 v = randomAbove(rng, t.normal);
        const glm::dvec2 uv = groundLitUv(t, v);
        ASSERT_GE(uv.x, 0.0);
        ASSERT_LE(uv.x, 1.0);
        ASSERT_GE(uv.y, 0.0);
        ASSERT_LE(uv.y, 1.0);
        EXPECT_LT(glm::length(groundLitDirection(t, uv) - v), 1e-12);
    }
}

TEST(GroundLit, texelCentresHoldTheExactSumsAndTheIrradianceIsTheLightsAboveTheHorizon) {
    std::mt19937 rng(2);
    const std::vector<GroundLitLight> lights = randomLights(rng, 40);
    Material m;
    m.roughness = 0.8f;
    const ShadingParams p = shadingParams(m);
    const glm::dvec3 n(0, 1, 0);
    const GroundLitTable t = buildGroundLitTable(p, true, n, lights, 16);
    glm::dvec3 irr(0.0);
    for (const GroundLitLight& L : lights)
        if (L.direction.y > 0) irr += L.direction.y * L.rgb;
    EXPECT_LT(glm::length(t.irradiance - irr), 1e-12);
    for (int j = 0; j < t.res; j += 5)
        for (int i = 0; i < t.res; i += 3) {
            const glm::dvec3 v = groundLitDirection(t, glm::dvec2((i + 0.5) / t.res, (j + 0.5) / t.res));
            glm::dvec3 hi, lo, eh, el;
            lookupGroundLit(t, v, &hi, &lo);
            sumGroundLit(p, true, n, lights, v, &eh, &el);
            EXPECT_LT(glm::length(hi - eh), 1e-6 * (1 + glm::length(eh)));
            EXPECT_LT(glm::length(lo - el), 1e-6 * (1 + glm::length(el)));
            EXPECT_GT(glm::length(eh) + glm::length(el), 0.0);
        }
    // Lambert only: no GGX parts at all.
    const GroundLitTable lambert = buildGroundLitTable(p, false, n, lights, 8);
    EXPECT_EQ(*std::max_element(lambert.hi.rgb.begin(), lambert.hi.rgb.end()), 0.0f);
    EXPECT_EQ(*std::max_element(lambert.lo.rgb.begin(), lambert.lo.rgb.end()), 0.0f);
}

// A cache carried across light sets gives each set the table a fresh build gives it, bit for bit:
// kept directions with new intensities (the slider's refit), new directions, and a material,
// normal or size of its own (which must not reuse the terms of another).
TEST(GroundLit, aTableFromTheCacheIsTheFreshTableOfItsOwnSet) {
    std::mt19937 rng(4);
    std::vector<GroundLitLight> lights = randomLights(rng, 24);
    Material rough, glossy;
    rough.roughness = 0.9f;
    glossy.roughness = 0.75f;
    const glm::dvec3 n(0, 1, 0), tilted = glm::normalize(glm::dvec3(0.2, 1, 0));
    GroundLitCache cache;
    auto same = [](const GroundLitTable& a, const GroundLitTable& b) { return a.hi.rgb == b.hi.rgb && a.lo.rgb == b.lo.rgb; };
    buildGroundLitTable(shadingParams(rough), true, n, lights, 16, &cache);
    for (GroundLitLight& L : lights) L.rgb *= 1.3, L.hiShare = 0.5 * L.hiShare;  // refit: same directions
    const std::vector<GroundLitLight> more = randomLights(rng, 3);
    lights.insert(lights.end(), more.begin(), more.end());
    EXPECT_TRUE(same(buildGroundLitTable(shadingParams(rough), true, n, lights, 16, &cache),
                     buildGroundLitTable(shadingParams(rough), true, n, lights, 16)));
    EXPECT_EQ(cache.parts.size(), 27u);
    lights.resize(20);  // fewer: only the set's own directions stay
    EXPECT_TRUE(same(buildGroundLitTable(shadingParams(rough), true, n, lights, 16, &cache),
                     buildGroundLitTable(shadingParams(rough), true, n, lights, 16)));
    EXPECT_EQ(cache.parts.size(), 20u);
    EXPECT_TRUE(same(buildGroundLitTable(shadingParams(glossy), true, n, lights, 16, &cache),
                     buildGroundLitTable(shadingParams(glossy), true, n, lights, 16)));
    EXPECT_TRUE(same(buildGroundLitTable(shadingParams(glossy), true, tilted, lights, 16, &cache),
                     buildGroundLitTable(shadingParams(glossy), true, tilted, lights, 16)));
    EXPECT_TRUE(same(buildGroundLitTable(shadingParams(glossy), true, tilted, lights, 8, &cache),
                     buildGroundLitTable(shadingParams(glossy), true, tilted, lights, 8)));
}

// The lookup's worst error at random views against the exact sum, relative to the sum's largest
// value over the views, for the table size and the roughnesses the renderer uses (kGroundLitRes,
// kGroundLitMinAlpha: alpha >= 0.5). The worst views lie within a degree of the horizon, where
// GGX with a light low on the other side peaks, and the warp toward the horizon is what keeps
// them small; at alpha 0.25 the error is large, so the renderer leaves such lobes to the loop.
// What the images move by is far less (GroundTilesRender.theGroundsTable...).
TEST(GroundLit, bilinearLookupsStayCloseToTheExactSums) {
    std::mt19937 rng(3);
    const std::vector<GroundLitLight> lights = randomLights(rng, 48);
    const glm::dvec3 n = glm::normalize(glm::dvec3(0.1, 1, 0.05));
    for (const auto& [rough, bound] : {std::pair{1.0, 1e-2}, std::pair{0.71, 8e-2}}) {
        Material m;
        m.roughness = float(rough);
        m.specular = 1.0f;
        const ShadingParams p = shadingParams(m);
        const GroundLitTable t = buildGroundLitTable(p, true, n, lights, 64);
        double worst = 0, scale = 0;
        for (int k = 0; k < 4000; ++k) {
            const glm::dvec3 v = randomAbove(rng, n);
            glm::dvec3 hi, lo, eh, el;
            lookupGroundLit(t, v, &hi, &lo);
            sumGroundLit(p, true, n, lights, v, &eh, &el);
            scale = std::max(scale, glm::length(eh + el));
            worst = std::max(worst, glm::length(hi + lo - eh - el));
        }
        EXPECT_GT(scale, 0.0);
        EXPECT_LT(worst, bound * scale) << "roughness " << rough;
    }
}

}  // namespace
}  // namespace envlight
