// Shadow-map fitting and budgets (core/render/shadow_setup.h): the map covers exactly what it must, and
// the tap counts respect lavapipe's loop-iteration limit.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

#include "core/frame.h"
#include "core/scene/scene.h"
#include "core/render/shadow_setup.h"
#include "shared/raster_layout.h"

namespace envlight {
namespace {

glm::dvec3 apply(const glm::dmat4& m, const glm::dvec3& p) { return glm::dvec3(m * glm::dvec4(p, 1.0)); }

TEST(ShadowSetup, fitMapsTheBoxCornersIntoTheClipVolumeTouchingEveryFace) {
    const Aabb box{{-2, 0, -1}, {3, 1.5, 2}};
    for (const glm::dvec3 dir : {glm::dvec3(0, 1, 0), glm::dvec3(0.3, 0.9, -0.2), glm::dvec3(1, 0.05, 0), glm::dvec3(0, -1, 0)}) {
        const ShadowFit f = fitShadow(dir, box, box);
        glm::dvec3 lo(INFINITY), hi(-INFINITY);
        for (int c = 0; c < 8; ++c) {
            const glm::dvec3 p((c & 1) ? box.hi.x : box.lo.x, (c & 2) ? box.hi.y : box.lo.y, (c & 4) ? box.hi.z : box.lo.z);
            const glm::dvec3 q = apply(f.clip, p);
            lo = glm::min(lo, q), hi = glm::max(hi, q);
        }
        // Inside, and tight up to the 1e-4-of-the-diagonal pad.
        for (int k = 0; k < 2; ++k) {
            EXPECT_GE(lo[k], -1.0);
            EXPECT_LE(hi[k], 1.0);
            EXPECT_LT(lo[k], -0.999);
            EXPECT_GT(hi[k], 0.999);
        }
        EXPECT_GE(lo.z, 0.0);
        EXPECT_LE(hi.z, 1.0);
        EXPECT_LT(lo.z, 0.001);
        EXPECT_GT(hi.z, 0.999);
        // Depth grows away from the light, and the axes are orthonormal and perpendicular to it.
        const glm::dvec3 l = glm::normalize(dir);
        EXPECT_LT(apply(f.clip, l).z, apply(f.clip, glm::dvec3(0.0)).z);
        EXPECT_NEAR(glm::dot(f.axisU, l), 0, 1e-12);
        EXPECT_NEAR(glm::dot(f.axisV, l), 0, 1e-12);
        EXPECT_NEAR(glm::dot(f.axisU, f.axisV), 0, 1e-12);
    }
}

// areaNearDepth is the least depth of the area box (within its pad), whatever the depth box adds
// nearer the light; with area = depth it is the map's near plane.
TEST(ShadowSetup, areaNearDepthIsTheLeastDepthOfTheAreaBox) {
    const Aabb area{{-0.5, 0, -0.5}, {0.5, 1, 0.5}}, ground{{-10, -0.01, -10}, {10, 1, 10}};
    for (const glm::dvec3 dir : {glm::dvec3(0, 1, 0), glm::dvec3(0.8, 0.45, 0.3), glm::dvec3(1, 0.05, 0)}) {
        const ShadowFit f = fitShadow(dir, area, ground);
        double least = INFINITY;
        for (int c = 0; c < 8; ++c)
            least = std::min(least, apply(f.clip, glm::dvec3((c & 1) ? area.hi.x : area.lo.x, (c & 2) ? area.hi.y : area.lo.y,
                                                             (c & 4) ? area.hi.z : area.lo.z)).z);
        EXPECT_LE(f.areaNearDepth, least);
        EXPECT_GT(f.areaNearDepth, least - 1e-3);
        EXPECT_EQ(fitShadow(dir, area, area).areaNearDepth, 0.0);
    }
    // A low light over the wide ground: the area lies far behind the map's near plane.
    EXPECT_GT(fitShadow({1, 0.05, 0}, area, ground).areaNearDepth, 0.4);
}

TEST(ShadowSetup, penumbraPadWidensTheRectangleAndLeavesTheDepthRangeAlone) {
    const Aabb box{{-1, 0, -1}, {1, 2, 1}};
    const ShadowFit a = fitShadow({0, 1, 0}, box, box), b = fitShadow({0, 1, 0}, box, box, 0.5);
    EXPECT_NEAR(b.extentU, a.extentU + 1.0, 1e-12);
    EXPECT_NEAR(b.extentV, a.extentV + 1.0, 1e-12);
    EXPECT_EQ(a.depthRange, b.depthRange);
    EXPECT_NEAR(penumbraPad(box, 0.1), std::sqrt(12.0) * std::tan(0.1), 1e-12);
    EXPECT_NEAR(penumbraPad(box, 3.0), std::sqrt(12.0) * std::tan(kMaxPenumbraAngle), 1e-12);
}

TEST(ShadowSetup, boundsExcludeOnlyTheLargestFlatMeshFromTheArea) {
    const Scene s = makeDefaultScene();
    const ShadowBounds b = shadowBounds(s);
    EXPECT_DOUBLE_EQ(b.depth.lo.x, -200.0);  // the ground is in the depth range
    EXPECT_GT(b.area.lo.x, -3.0);            // but not in the area
    EXPECT_LT(b.area.hi.x, 3.0);
    EXPECT_TRUE(isFlatMesh(s.meshes[0]));
    for (size_t i = 1; i < s.meshes.size(); ++i) EXPECT_FALSE(isFlatMesh(s.meshes[i])) << i;
    // One mesh alone keeps everything.
    Scene one;
    one.meshes = {s.meshes[0]};
    const ShadowBounds b1 = shadowBounds(one);
    EXPECT_DOUBLE_EQ(b1.area.lo.x, -200.0);
    EXPECT_EQ(b1.ground, -1);
    EXPECT_FALSE(groundCannotOcclude(b1, {0, 1, 0}));
}

TEST(ShadowSetup, groundIsSkippableOnlyForLightsOnTheSideOfEverythingElse) {
    Scene s = makeDefaultScene();  // ground y = 0, every object above it
    const ShadowBounds b = shadowBounds(s);
    ASSERT_EQ(b.ground, 0);
    EXPECT_NEAR(std::abs(b.groundSide.y), 1.0, 1e-12);
    EXPECT_TRUE(groundCannotOcclude(b, glm::normalize(glm::dvec3(0.3, 0.2, 0.1))));
    EXPECT_FALSE(groundCannotOcclude(b, glm::normalize(glm::dvec3(0.3, -0.2, 0.1))));  // from below: it blocks
    EXPECT_FALSE(groundCannotOcclude(b, {1, 0, 0}));                                   // grazing: drawn
    // An object through the ground: both sides hold geometry, so the ground is always drawn.
    s.meshes[1].positions.push_back({0.0f, -1.0f, 0.0f});
    const ShadowBounds both = shadowBounds(s);
    EXPECT_EQ(both.ground, 0);
    EXPECT_FALSE(groundCannotOcclude(both, {0, 1, 0}));
    EXPECT_FALSE(groundCannotOcclude(both, {0, -1, 0}));
}

TEST(ShadowSetup, tapCountsStayUnderTheLoopLimitAndTheBudget) {
    for (int n = 1; n <= 4096; n = n < 16 ? n + 1 : n * 2) {
        const TapCounts t = tapsFor(n, kDefaultTapBudget);
        const int taps = t.blocker + t.filter;
        EXPECT_LE(int64_t(n) * (1 + taps), 60000) << n;  // below 65535 even counted per invocation
        EXPECT_LE(taps, RASTER_MAX_TAPS);
        EXPECT_LE(n * taps, kDefaultTapBudget);
        if (t.soft) {
            EXPECT_GE(t.filter, 2);
        }
    }
    EXPECT_TRUE(tapsFor(16, kDefaultTapBudget).soft);
    EXPECT_EQ(tapsFor(16, kDefaultTapBudget).blocker + tapsFor(16, kDefaultTapBudget).filter, 32);
    EXPECT_TRUE(tapsFor(128, kDefaultTapBudget).soft);
    EXPECT_FALSE(tapsFor(256, kDefaultTapBudget).soft);
    EXPECT_FALSE(tapsFor(1024, kDefaultTapBudget).soft);
}

TEST(ShadowSetup, autoResolutionSpendsAtMostSixtyFourMillionTexels) {
    EXPECT_EQ(autoShadowResolution(1), 1024);
    EXPECT_EQ(autoShadowResolution(16), 1024);
    EXPECT_EQ(autoShadowResolution(64), 1024);
    EXPECT_EQ(autoShadowResolution(256), 512);
    EXPECT_EQ(autoShadowResolution(1024), 256);
    EXPECT_EQ(autoShadowResolution(2048), 256);
    for (int n : {16, 64, 200, 1024}) EXPECT_LE(double(autoShadowResolution(n)) * autoShadowResolution(n) * n, 64.0 * 1024 * 1024);
}

}  // namespace
}  // namespace envlight
