// The raster renderer's shadows against what geometry says: shadows exactly where occluders are,
// penumbrae sized by the light's region, faint lights' one tap beside bright lights' PCSS, every
// light of a thousand contributing, shadow maps kept across camera moves.

#include <ImfRgbaFile.h>
#include <gtest/gtest.h>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <glm/geometric.hpp>
#include "core/frame.h"
#include "core/image/image_compare.h"
#include "core/reference/reference.h"
#include "core/render/shadow_groups.h"
#include "core/render/shadow_setup.h"
#include "core/sky.h"
#include "gpu/raster/raster.h"
#include "gpu/raster/raster_test_util.h"
#include "gpu/vk/test_context.h"

namespace envlight::gpu {
namespace {

using namespace rastertest;

// lavapipe ends a shader invocation after 65535 loop iterations; lights beyond that would vanish
// silently. 1024 lights with the largest tap count (32 per light: 1024 x 33 iterations) must
// still all arrive: the furnace value with every one of them.
TEST_F(Render, aThousandLightsWithFullSoftShadowTapsAllContribute) {
    const EnvMap map = constantMap(64, 32, 1.0f);
    const std::vector<Light> lights = lightsOf(map, 1024);
    RasterOptions ro;
    ro.specular = false;
    ro.shadowResolution = 64;
    ro.tapBudget = 1 << 20;
    RasterRenderer r(ctx(), ro);
    r.setLights(lights);
    r.setScene(sceneOf({square({0, 0, 0}, {0, 1, 0}, 10.0f)}));
    r.setCamera(lookAt({0, 3, 0}, {0, 0, 0}, 8, 8, 30, {1, 0, 0}));
    const RasterImage img = r.render();
    ASSERT_TRUE(r.stats().soft);
    ASSERT_EQ(r.stats().blockerTaps + r.stats().filterTaps, 32);
    // Past kDefaultShadowGroups lights, groups of lights share maps (core/render/shadow_groups.h);
    // every light still contributes its own term.
    ASSERT_EQ(r.stats().shadowMaps, kDefaultShadowGroups);
    double E = 0;
    for (const Light& l : lights) E += l.rgb[0] * std::max(0.0, l.direction.y);
    for (size_t k = 0; k < img.alpha.size(); ++k) ASSERT_NEAR(img.rgb.rgb[3 * k], E / kPi, 1e-4);
}

// ---------------------------------------------------------------------------------------------
// A box above a plane and a point-like light (solid angle 0: a hard shadow in either mode):
// ground pixels are black exactly where the ray from the ground point toward the light hits the
// box, and lit (albedo 1: radiance n.l) elsewhere. Pixels within 2.5 shadow texels of the
// shadow's edge are not judged (the map's resolution decides there).
TEST_F(Render, boxAbovePlaneCastsAShadowExactlyWhereGeometrySays) {
    const glm::dvec3 lo(-1, 1, -1), hi(1, 2, 1);
    const Scene scene = sceneOf({square({0, 0, 0}, {0, 1, 0}, 4.0f), box(glm::vec3(lo), glm::vec3(hi))});
    const Camera cam = lookAt({0.5, 9, 7}, {0, 0, 0}, 160, 120, 50);
    for (const glm::dvec3 dir : {glm::dvec3(0, 1, 0), glm::dvec3(0.5, 1, 0.3)}) {
        for (const bool soft : {true, false}) {
            RasterOptions ro;
            ro.specular = false;
            ro.softShadows = soft;
            ro.shadowResolution = 512;
            RasterRenderer r(ctx(), ro);
            r.setScene(scene);
            const Light light = pointLight(dir, kPi);
            r.setLights({light});
            r.setCamera(cam);
            const RasterImage img = r.render();
            const ShadowBounds sb = shadowBounds(scene);
            const ShadowFit fit = fitShadow(light.direction, sb.area, sb.depth, penumbraPad(sb.area, 0));
            const double margin = 2.5 * std::max(fit.extentU, fit.extentV) / r.stats().shadowResolution;
            auto shadowed = [&](glm::dvec3 p) { return hitBox(p, light.direction, lo, hi) > 0; };
            int lit = 0, dark = 0;
            for (int y = 0; y < cam.height; ++y)
                for (int x = 0; x < cam.width; ++x) {
                    const std::optional<glm::dvec3> ground = groundPointSeen(cam, x, y, lo, hi, 1e-3);
                    if (!ground) continue;  // sky, the box itself, or off the ground square
                    const glm::dvec3 p = *ground;
                    const bool s = shadowed(p);
                    bool certain = true;
                    for (int k = 0; k < 8 && certain; ++k) {
                        const double a = k * kPi / 4;
                        certain = shadowed(p + margin * glm::dvec3(std::cos(a), 0, std::sin(a))) == s;
                    }
                    if (!certain) continue;
                    const float* px = img.rgb.pixel(x, y);
                    if (s) {
                        ++dark;
                        ASSERT_EQ(px[0], 0.0f) << "pixel " << x << "," << y << " should be in shadow";
                    } else {
                        ++lit;
                        ASSERT_NEAR(px[0], light.direction.y, 1e-4) << "pixel " << x << "," << y << " should be lit";
                    }
                }
            EXPECT_GT(lit, 1000);
            EXPECT_GT(dark, 100);
        }
    }
}

// A light whose region has angular radius a = 0.15 rad, straight above a box floating 1 unit over
// the ground (top at 2). PCSS stores the box top as the blocker, so its penumbra radius on the
// ground is R = (2 - 0) tan a. Judged along the signed distance d of a ground point from the
// box's footprint edge (d < 0 under the box): umbra (black) for d < -R, full light for d > R
// (each with a 3-texel margin), a partial band around the edge, and visibility that grows with d.
// The camera looks from the side, through the gap under the box.
TEST_F(Render, areaLightShadowHasAnUmbraAPenumbraOfTheRegionsWidthAndFullLightOutside) {
    const double a = 0.15;
    const Light light = pointLight({0, 1, 0}, kPi, kTwoPi * (1 - std::cos(a)));
    ASSERT_NEAR(regionAngularRadius(light), a, 1e-12);
    const glm::dvec3 lo(-1, 1, -1), hi(1, 2, 1);
    const Scene scene = sceneOf({square({0, 0, 0}, {0, 1, 0}, 4.0f), box(glm::vec3(lo), glm::vec3(hi))});
    const Camera cam = lookAt({5, 4, 0.3}, {0.9, 0, 0.2}, 160, 120, 40);
    RasterOptions ro;
    ro.specular = false;
    ro.shadowResolution = 512;
    RasterRenderer r(ctx(), ro);
    r.setScene(scene);
    r.setLights({light});
    r.setCamera(cam);
    const RasterImage img = r.render();
    ASSERT_TRUE(r.stats().soft);
    const double R = 2.0 * std::tan(a);
    const ShadowBounds sb = shadowBounds(scene);
    const ShadowFit fit = fitShadow(light.direction, sb.area, sb.depth, penumbraPad(sb.area, a));
    const double margin = 3 * std::max(fit.extentU, fit.extentV) / 512;
    int umbra = 0, lit = 0, partial = 0, band = 0;
    const int bins = 8;
    double binSum[bins] = {}, binCount[bins] = {};
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const std::optional<glm::dvec3> ground = groundPointSeen(cam, x, y, lo, hi, 0);
            if (!ground) continue;
            const glm::dvec3 p = *ground;
            // Signed distance to the footprint's edge: exact inside, the nearest side's outside.
            const double d = std::max(std::abs(p.x), std::abs(p.z)) - 1.0;
            const float v = img.rgb.pixel(x, y)[0];
            ASSERT_GE(v, 0.0f);
            ASSERT_LE(v, 1.0f + 1e-4f);
            if (d < -(R + margin)) {
                ++umbra;
                ASSERT_LT(v, 1e-4f) << x << "," << y << " d " << d;
            } else if (d > R + margin) {
                ++lit;
                ASSERT_NEAR(v, 1.0f, 1e-4) << x << "," << y << " d " << d;
            } else if (std::abs(d) < R / 2) {
                ++band;
                partial += v > 0.05f && v < 0.95f;
            }
            if (std::abs(d) < R) {
                const int k = std::min(bins - 1, int((d + R) / (2 * R) * bins));
                binSum[k] += v, binCount[k] += 1;
            }
        }
    EXPECT_GT(umbra, 50);
    EXPECT_GT(lit, 1000);
    EXPECT_GT(band, 50);
    EXPECT_GT(partial, band / 2) << "the band around the edge should be mostly partial";
    for (int k = 1; k < bins; ++k) {
        ASSERT_GT(binCount[k], 0);
        EXPECT_GE(binSum[k] / binCount[k], binSum[k - 1] / binCount[k - 1] - 0.03) << "bin " << k;
    }
}

// ---------------------------------------------------------------------------------------------
// Soft shadows with the given share, diffuse only and no split-sum (so no concentrated loop):
// the image is a sum over the lights' shadowed irradiance.
RasterOptions diffuseSoft(int shadowRes, double pcssMinShare) {
    RasterOptions ro;
    ro.specular = false;
    ro.splitSum = false;
    ro.shadowResolution = shadowRes;
    ro.pcssMinShare = pcssMinShare;
    return ro;
}

// RasterOptions::pcssMinShare: with soft shadows a light under the share gets the hard pipeline's
// one tap, the others keep PCSS. The renderer is linear in its lights and fits each map to its
// own light, so the image of a bright area light A and a faint one B (0.5 % of the light) with
// the share at 1 % is A's soft image plus B's hard image, each rendered alone; and it differs
// from the all-PCSS image (share 0) only in B's penumbra, by less than B's light.
TEST_F(Render, aLightUnderThePcssShareGetsTheHardTapAndTheOthersKeepPcss) {
    const double a = 0.15;
    const Light A = pointLight({0.2, 1, 0.1}, kPi, kTwoPi * (1 - std::cos(a)));
    const Light B = pointLight({-0.5, 1, 0.3}, 0.005 * kPi / 0.995, kTwoPi * (1 - std::cos(a)));
    const Scene scene = sceneOf({square({0, 0, 0}, {0, 1, 0}, 4.0f), box({-1, 0.5f, -1}, {1, 1.5f, 1})});
    const Camera cam = lookAt({5, 4, 0.3}, {0.2, 0, 0.2}, 160, 120, 45);
    const EnvMap map = constantMap(64, 32, 0.0f);
    const RasterOptions ro = diffuseSoft(512, 0.01);
    RasterStats st;
    const RasterImage mixed = renderWith(ctx(), ro, scene, map, {A, B}, cam, &st);
    ASSERT_TRUE(st.soft);
    EXPECT_EQ(st.oneTapMaps, 1);
    const RasterImage softA = renderWith(ctx(), ro, scene, map, {A}, cam, &st);
    EXPECT_EQ(st.oneTapMaps, 0);
    RasterOptions hard = ro;
    hard.softShadows = false;
    const RasterImage hardB = renderWith(ctx(), hard, scene, map, {B}, cam);
    RasterOptions all = ro;
    all.pcssMinShare = 0;
    const RasterImage pcss = renderWith(ctx(), all, scene, map, {A, B}, cam, &st);
    EXPECT_EQ(st.oneTapMaps, 0);
    const double bLight = B.rgb[0] / kPi;  // B's radiance on a white floor facing it, at most
    double maxFromPcss = 0;
    int geometry = 0;
    for (size_t k = 0; k < mixed.alpha.size(); ++k) {
        if (mixed.alpha[k] < 0.5f) continue;
        ++geometry;
        const double m = mixed.rgb.rgb[3 * k], want = softA.rgb.rgb[3 * k] + hardB.rgb.rgb[3 * k];
        ASSERT_NEAR(m, want, 1e-5) << "pixel " << k;
        const double fromPcss = std::abs(m - pcss.rgb.rgb[3 * k]);
        ASSERT_LE(fromPcss, bLight + 1e-5) << "pixel " << k;
        maxFromPcss = std::max(maxFromPcss, fromPcss);
    }
    ASSERT_GT(geometry, 10000);
    // B's hard edge against its PCSS penumbra: a real difference, of B's order.
    EXPECT_GT(maxFromPcss, 0.2 * bLight);
}

// The same split with many maps, at every class of list position the shader treats apart:
// within the first word of cull bits, at 32, in the second word, at 64 and past it (the plain
// loops). 100 lights, one map each (shadowGroups 128), the first K with PCSS by their share
// (Light::luminance) and the rest with one tap; only light q has any light (rgb), so the
// others add nothing and look nothing up. Then light q's image is its hard image exactly where
// q >= K, and differs from it (PCSS's penumbra) where q < K. Judged on a second floor drawn as
// an ordinary mesh, whose pixels take the cull-bit loops (the ground's take its tiles' lists).
// (The hard image is the reference: a soft render at another share would run the same masks.)
TEST_F(Render, aMapsPcssOrOneTapFollowsItsShareAtEveryListPosition) {
    const double a = 0.12;
    std::vector<Light> lights;
    for (int i = 0; i < 100; ++i) {
        const double phi = i * 2.39996322972865332, elevation = 0.7 + 0.6 * (i % 10) / 10.0;
        const glm::dvec3 d(std::cos(phi) * std::cos(elevation), std::sin(elevation), std::sin(phi) * std::cos(elevation));
        lights.push_back(pointLight(d, 0.0, kTwoPi * (1 - std::cos(a))));
    }
    const glm::dvec3 lo(-1, 0.5, -1), hi(1, 1.5, 1);
    const Scene scene = sceneOf({square({0, 0, 0}, {0, 1, 0}, 4.0f), box(glm::vec3(lo), glm::vec3(hi)),
                                 square({0, 0.01f, 0}, {0, 1, 0}, 2.5f)});
    const Camera cam = lookAt({5, 4, 0.3}, {0.2, 0, 0.2}, 128, 96, 45);
    const EnvMap map = constantMap(64, 32, 0.0f);
    RasterOptions ro = diffuseSoft(256, 1e-3);
    ro.shadowGroups = 128;
    RasterOptions hard = ro;
    hard.softShadows = false;
    const std::pair<int, int> cases[] = {{10, 20}, {31, 32}, {32, 40}, {45, 64}, {63, 64}, {64, 70}, {69, 70},  // PCSS
                                         {25, 20}, {40, 32}, {50, 40}, {66, 64}, {80, 70}};                  // one tap
    for (const auto& [q, K] : cases) {
        std::vector<Light> set = lights;
        for (int i = 0; i < 100; ++i) set[size_t(i)].luminance = i < K ? 1.0 : 1e-6;
        for (double& c : set[size_t(q)].rgb) c = 1.0;
        RasterStats st;
        const RasterImage soft = renderWith(ctx(), ro, scene, map, set, cam, &st);
        ASSERT_TRUE(st.soft);
        ASSERT_EQ(st.shadowMaps, 100);
        EXPECT_EQ(st.oneTapMaps, 100 - K);
        const RasterImage h = renderWith(ctx(), hard, scene, map, set, cam);
        double worst = 0;
        int floor = 0;
        for (int y = 0; y < cam.height; ++y)
            for (int x = 0; x < cam.width; ++x) {
                const std::optional<glm::dvec3> p = groundPointSeen(cam, x, y, lo, hi, 0);
                if (!p || std::abs(p->x) > 2.4 || std::abs(p->z) > 2.4) continue;  // not the second floor
                ++floor;
                const size_t k = size_t(y) * size_t(cam.width) + size_t(x);
                worst = std::max(worst, std::abs(double(soft.rgb.rgb[3 * k]) - h.rgb.rgb[3 * k]));
            }
        ASSERT_GT(floor, 1000);
        if (q < K)
            EXPECT_GT(worst, 0.02) << "position " << q << " of " << K << " PCSS maps should have PCSS";
        else
            EXPECT_LT(worst, 1e-5) << "position " << q << " past " << K << " PCSS maps should have one tap";
    }
}

// ---------------------------------------------------------------------------------------------
TEST_F(Render, shadowMapsAreRebuiltForNewLightsOrGeometryButNotForCameraMoves) {
    const Scene scene = sceneOf({square({0, 0, 0}, {0, 1, 0}, 4.0f), box({-1, 1, -1}, {1, 2, 1})});
    RasterOptions ro;
    ro.shadowResolution = 128;
    RasterRenderer r(ctx(), ro);
    r.setScene(scene);
    r.setLights({pointLight({0.2, 1, 0.1}, 3.0)});
    const Camera a = lookAt({0, 6, 6}, {0, 0, 0}, 48, 32, 50), b = lookAt({5, 3, -2}, {0, 0.5, 0}, 64, 40, 40);
    r.setCamera(a);
    const RasterImage first = r.render();
    EXPECT_EQ(r.shadowPasses(), 1);
    EXPECT_TRUE(r.stats().shadowRebuilt);
    r.setCamera(b);  // another view and another size
    r.render();
    r.setCamera(a);
    const RasterImage again = r.render();
    EXPECT_EQ(r.shadowPasses(), 1);
    EXPECT_FALSE(r.stats().shadowRebuilt);
    EXPECT_EQ(r.stats().shadowMs, 0.0);
    EXPECT_EQ(first.rgb.rgb, again.rgb.rgb);  // the kept maps give the same image, bit for bit
    r.setSoftShadows(false);                  // shading-only change
    r.render();
    EXPECT_EQ(r.shadowPasses(), 1);
    r.setLights({pointLight({-0.3, 1, 0.2}, 3.0)});
    r.render();
    EXPECT_EQ(r.shadowPasses(), 2);
    r.setScene(scene);
    r.render();
    EXPECT_EQ(r.shadowPasses(), 3);
    r.render();
    EXPECT_EQ(r.shadowPasses(), 3);
    // A new map changes the penumbra sizes and with them the maps' padded rectangles.
    r.setEnvironment(constantMap(16, 8, 1.0f));
    r.render();
    EXPECT_EQ(r.shadowPasses(), 4);
}

}  // namespace
}  // namespace envlight::gpu
