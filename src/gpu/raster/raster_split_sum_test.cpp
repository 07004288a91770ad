// The raster renderer's split-sum specular (core/render/split_sum.h, shade.frag) against its plain
// C++ terms: a white furnace (a uniform map has no concentrated part, so the whole lobe comes
// from the prefiltered map, which is the constant itself at every level, times the BRDF table),
// and the switch back to the lights' specular.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include <glm/geometric.hpp>

#include "core/frame.h"
#include "core/reference/reference.h"
#include "core/render/split_sum.h"
#include "core/sky.h"
#include "gpu/raster/raster.h"
#include "gpu/raster/raster_test_util.h"
#include "gpu/vk/test_context.h"

namespace envlight::gpu {
namespace {

using namespace rastertest;
using SplitSumRender = GpuTest;

// The table as the sampler reads it: bilinear between texel centres, clamped at the edges.
double lutAt(const BrdfLut& lut, double nv, double rough, double& maxStep) {
    const int n = lut.size;
    const double u = std::clamp(nv * n - 0.5, 0.0, n - 1.0), w = std::clamp(rough * n - 0.5, 0.0, n - 1.0);
    const int i0 = int(u), j0 = int(w), i1 = std::min(i0 + 1, n - 1), j1 = std::min(j0 + 1, n - 1);
    auto ab = [&](int i, int j) {
        const size_t k = 2 * (size_t(j) * size_t(n) + size_t(i));
        return double(lut.ab[k]) + double(lut.ab[k + 1]);  // F0 = F90 = 1
    };
    const double fu = u - i0, fw = w - j0;
    const double a00 = ab(i0, j0), a10 = ab(i1, j0), a01 = ab(i0, j1), a11 = ab(i1, j1);
    maxStep = std::max({std::abs(a10 - a00), std::abs(a11 - a01), std::abs(a01 - a00), std::abs(a11 - a10)});
    return (a00 * (1 - fu) + a10 * fu) * (1 - fw) + (a01 * (1 - fu) + a11 * fu) * fw;
}

// White furnace, a mirror-like metal (F0 = F90 = 1, no diffuse) on a plane seen at many angles:
// every pixel is the table's A + B at its n.v, as the C++ table gives it. Tolerance: the
// sampler's filter weights (the device's subTexelPrecisionBits b, at least 4 in Vulkan: 2^-b of
// the step between neighbouring entries, per axis), plus 1e-4 relative for float arithmetic. With the lights'
// specular instead, the same plane is N highlights on black: far from it.
TEST_F(SplitSumRender, whiteFurnaceMetalPlaneReflectsTheBrdfTablesAlbedoAtEveryViewAngle) {
    const EnvMap map = constantMap(128, 64, 1.0f);
    const std::vector<Light> lights = lightsOf(map, 64);
    const BrdfLut lut = computeBrdfLut(32, 512);  // the renderer's table
    const Material chrome{glm::vec3(1.0f), 0.15f, 1.0f, 1.0f};
    const Camera cam = lookAt({0, 1.5, 3.5}, {0, 0, 0}, 48, 32, 60);
    const double weightStep = std::ldexp(1.0, -int(ctx().props.limits.subTexelPrecisionBits));
    for (const bool split : {true, false}) {
        RasterOptions ro;
        ro.splitSum = split;
        ro.shadowResolution = 256;
        RasterRenderer r(ctx(), ro);
        r.setScene(sceneOf({square({0, 0, 0}, {0, 1, 0}, 10.0f)}, chrome));
        r.setEnvironment(map);
        r.setLights(lights);
        r.setCamera(cam);
        const RasterImage img = r.render();
        int checked = 0, far = 0;
        for (int y = 0; y < cam.height; ++y)
            for (int x = 0; x < cam.width; ++x) {
                const size_t k = size_t(y) * size_t(cam.width) + size_t(x);
                if (img.alpha[k] < 0.5f) continue;
                const glm::dvec3 d = cameraRayDirection(cam, x + 0.5, y + 0.5);
                const double nv = -d.y;  // n = +Y, v = -d
                double step = 0;
                const double want = lutAt(lut, nv, 0.15, step);
                const double tol = 2.0 * step * weightStep + 1e-4 * want;
                for (int c = 0; c < 3; ++c) {
                    const double got = img.rgb.rgb[3 * k + size_t(c)];
                    if (split)
                        ASSERT_NEAR(got, want, tol) << "pixel " << x << "," << y << " n.v " << nv;
                    else if (std::abs(got - want) > 0.2 * want)
                        ++far;
                }
                ++checked;
            }
        EXPECT_GT(checked, cam.width * cam.height / 3);
        if (!split) {
            EXPECT_GT(far, checked / 2);  // the lights' highlights: not the map
        }
    }
}

// Where the lights resolve the lobe (alpha at least the lights' spacing) the split-sum weight is
// 0: both settings render the same image (a rough dielectric, 16 lights, the sky).
TEST_F(SplitSumRender, roughLobesWiderThanTheLightsSpacingKeepTheLightsSpecular) {
    const EnvMap map = constantMap(128, 64, 1.0f);
    const std::vector<Light> lights = lightsOf(map, 16);
    const Material rough{glm::vec3(0.5f, 0.4f, 0.3f), 1.0f, 0.0f, 1.0f};  // alpha 1 > sqrt(4 pi / 16)
    auto renderWith = [&](bool split) {
        RasterOptions ro;
        ro.splitSum = split;
        ro.shadowResolution = 256;
        RasterRenderer r(ctx(), ro);
        r.setScene(sceneOf({square({0, 0, 0}, {0, 1, 0}, 10.0f), box({-0.5f, 0, -0.5f}, {0.5f, 1, 0.5f})}, rough));
        r.setEnvironment(map);
        r.setLights(lights);
        r.setCamera(lookAt({0, 2, 4}, {0, 0, 0}, 48, 32, 60));
        return r.render();
    };
    const RasterImage a = renderWith(true), b = renderWith(false);
    ASSERT_EQ(a.rgb.rgb.size(), b.rgb.rgb.size());
    for (size_t i = 0; i < a.rgb.rgb.size(); ++i) ASSERT_NEAR(a.rgb.rgb[i], b.rgb.rgb[i], 1e-5f * (1.0f + b.rgb.rgb[i]));
}

// setSplitSum switches a renderer (the bench's rows): the chain is prepared on the first switch
// to split-sum, and each setting renders what a renderer made with it renders (the sky: the
// sun is L_hi, so the lights' shares matter too).
TEST_F(SplitSumRender, switchingTheSpecularOnARendererMatchesARendererMadeWithIt) {
    const EnvMap sky = makeDefaultSky(256, 128);
    const std::vector<Light> lights = lightsOf(sky, 16);
    const Scene scene = sceneOf({square({0, 0, 0}, {0, 1, 0}, 10.0f), box({-0.5f, 0, -0.5f}, {0.5f, 1, 0.5f}, 1)},
                                Material{glm::vec3(0.9f), 0.1f, 1.0f, 1.0f});
    const Camera cam = lookAt({0, 2, 4}, {0, 0.5, 0}, 48, 32, 60);
    auto made = [&](bool split) {
        RasterOptions ro;
        ro.splitSum = split;
        ro.shadowResolution = 256;
        auto r = std::make_unique<RasterRenderer>(ctx(), ro);
        r->setScene(scene);
        r->setEnvironment(sky);
        r->setLights(lights);
        r->setCamera(cam);
        return r;
    };
    const std::vector<float> split = made(true)->render().rgb.rgb, light = made(false)->render().rgb.rgb;
    EXPECT_NE(split, light);
    const std::unique_ptr<RasterRenderer> switched = made(false);
    RasterRenderer& r = *switched;
    EXPECT_EQ(r.render().rgb.rgb, light);
    r.setSplitSum(true);
    EXPECT_EQ(r.render().rgb.rgb, split);
    r.setSplitSum(false);
    EXPECT_EQ(r.render().rgb.rgb, light);
}

}  // namespace
}  // namespace envlight::gpu

namespace envlight::gpu {
namespace {

RasterImage renderHard(Context& context, bool split, const Scene& scene, const EnvMap& map,
                       const std::vector<Light>& lights, const Camera& cam) {
    RasterOptions ro;
    ro.splitSum = split;
    ro.softShadows = false;
    ro.shadowResolution = 1024;
    return renderWith(context, ro, scene, map, lights, cam);
}

// A black map but for a disc sun of `radius` rad around `sun` at radiance 1000 (grey); its pixels
// in *pixels: direction and L dOmega.
EnvMap discSunMap(const glm::dvec3& sun, double radius, std::vector<std::pair<glm::dvec3, double>>& pixels) {
    EnvMap map = constantMap(512, 256, 0.0f);
    for (int y = 0; y < map.height; ++y)
        for (int x = 0; x < map.width; ++x) {
            const glm::dvec3 d = directionFromThetaPhi(pixelTheta(y, map.height), pixelPhi(x, map.width));
            if (std::acos(std::min(1.0, glm::dot(d, sun))) >= radius) continue;
            for (int c = 0; c < 3; ++c) map.pixel(x, y)[c] = 1000.0f;
            pixels.emplace_back(d, 1000.0 * pixelSolidAngleExact(y, map.width, map.height));
        }
    return map;
}

// With hard shadows, the maps of the lights that carry the map's concentrated part get PCSS:
// a sun of radius 0.08 rad over a box 1 high casts a penumbra about 0.16 wide (two pixels
// here) where one hard tap per map draws a step. Counted: ground pixels between 10 % and 90 %
// of the lit ground's level; with --specular lights (the report's method) every map stays hard.
TEST_F(SplitSumRender, hardShadowsSoftenTheConcentratedLightsShadowEdge) {
    EnvMap map = constantMap(256, 128, 0.05f);
    const glm::dvec3 sun = glm::normalize(glm::dvec3(0.3, 0.9, 0.2));
    for (int y = 0; y < map.height; ++y)
        for (int x = 0; x < map.width; ++x) {
            const glm::dvec3 d = directionFromThetaPhi(pixelTheta(y, map.height), pixelPhi(x, map.width));
            if (std::acos(std::min(1.0, glm::dot(d, sun))) < 0.08)
                for (int c = 0; c < 3; ++c) map.pixel(x, y)[c] = 500.0f;
        }
    const std::vector<Light> lights = lightsOf(map, 4);
    const Scene scene = sceneOf({square({0, 0, 0}, {0, 1, 0}, 4.0f), box({-0.5f, 0, -0.5f}, {0.5f, 1, 0.5f})},
                                Material{glm::vec3(0.8f), 1.0f, 0.0f, 0.0f});
    const Camera cam = lookAt({0, 8, 0.01}, {0, 0, 0}, 96, 96, 40);
    auto intermediate = [&](bool split) {
        const RasterImage img = renderHard(ctx(), split, scene, map, lights, cam);
        std::vector<double> ground;
        for (int y = 0; y < cam.height; ++y)
            for (int x = 0; x < cam.width; ++x)
                if (groundPointSeen(cam, x, y, {-0.5, 0, -0.5}, {0.5, 1, 0.5}, 1e-3))
                    ground.push_back(img.rgb.pixel(x, y)[1]);
        const double lit = *std::max_element(ground.begin(), ground.end());
        const double dark = *std::min_element(ground.begin(), ground.end());
        int n = 0;
        for (double g : ground) n += g > dark + 0.1 * (lit - dark) && g < dark + 0.9 * (lit - dark);
        return n;
    };
    const int soft = intermediate(true), hard = intermediate(false);
    EXPECT_GT(soft, 2 * hard + 10);
}

// A lobe about as narrow as the sun: the glint is the GGX term integrated over the sun's disc,
// not the term at its centre (shade.frag discGgx). A black map but for a disc sun of radius
// 0.04 rad (all of it L_hi), a mirror-like metal plane (F0 = F90 = 1, no diffuse, alpha 0.04:
// the hardest case the rule meets, a lobe as wide as the disc) seen around the sun's
// reflection, no occluders. Three images per pixel, from the C++ terms (brdf.h brdfCos):
//  - exact: sum over the sun's pixels of the GGX term x L dOmega;
//  - rule: the mean over each light's 24 L_hi points (ConcentratedPixels::fractions: HiLobe
//    points, the centroids of equal-energy cells of its pixels stretched to their variance);
//  - point: each light's GGX term at its direction times its irradiance.
// The raster must match the rule to float precision (0.5 %) everywhere the glint holds 5 % of
// its peak, and the point be more than 20 % off in one light. The rule, with the sun whole and
// cut into 2 and 4 lights: within 0.5 % of exact, and never worse with more lights, the
// property a uniform ellipse per light lacks (a half disc is not an ellipse). 8 lights would leave the
// 8th sun map out of the concentrated loop (RASTER_MAX_CONCENTRATED), a point again.
TEST_F(SplitSumRender, narrowLobeReflectsTheSunsDiscNotItsCentre) {
    const glm::dvec3 sun = glm::normalize(glm::dvec3(0.5, 0.6, 0.3));
    std::vector<std::pair<glm::dvec3, double>> sunPixels;  // direction, L dOmega
    const EnvMap map = discSunMap(sun, 0.04, sunPixels);
    const Material metal{glm::vec3(1.0f), 0.2f, 1.0f};  // alpha = 0.2^2 = the sun's radius
    const ShadingParams sp = shadingParams(metal);
    ShadingTerms specOnly;
    specOnly.diffuse = false;
    const Scene scene = sceneOf({square({0, 0, 0}, {0, 1, 0}, 4.0f)}, metal);
    const glm::dvec3 mirror(-sun.x, sun.y, -sun.z);  // the sun's reflection at the origin
    const Camera cam = lookAt(5.0 * mirror, {0, 0, 0}, 64, 64, 20);
    const glm::dvec3 n(0, 1, 0);
    double previousRule = 1.0;
    for (int count : {1, 2, 4}) {
        const std::vector<Light> lights = lightsOf(map, count);
        bool consistent = true;
        std::vector<float> radii;
        std::vector<HiLobe> lobes;
        const std::vector<float> h =
            ConcentratedPixels(map, concentratedThreshold(map)).fractions(map, lights, consistent, &radii, &lobes);
        ASSERT_TRUE(consistent);
        auto ruleAt = [&](const glm::dvec3& v, size_t i) {
            double sum = 0;
            for (const glm::vec3& p : lobes[i].points) sum += brdfCos(sp, n, v, glm::dvec3(p), specOnly).y;
            return sum / double(kHiPoints);
        };
        const RasterImage img = renderHard(ctx(), true, scene, map, lights, cam);
        std::vector<glm::dvec3> images;  // per pixel: exact, rule, point
        double peak = 0;
        for (int y = 0; y < cam.height; ++y)
            for (int x = 0; x < cam.width; ++x) {
                const glm::dvec3 v = -glm::normalize(cameraRayDirection(cam, x + 0.5, y + 0.5));
                glm::dvec3 e(0.0);
                for (const auto& [l, w] : sunPixels) e.x += brdfCos(sp, n, v, l, specOnly).y * w;
                for (size_t i = 0; i < lights.size(); ++i) {
                    const double pointTerm = brdfCos(sp, n, v, glm::normalize(lights[i].direction), specOnly).y;
                    e.y += (h[i] * ruleAt(v, i) + (1.0 - h[i]) * pointTerm) * lights[i].rgb[1];
                    e.z += pointTerm * lights[i].rgb[1];
                }
                images.push_back(e);
                peak = std::max(peak, e.x);
            }
        double raster = 0, rule = 0, point = 0;
        int counted = 0;
        for (int y = 0; y < cam.height; ++y)
            for (int x = 0; x < cam.width; ++x) {
                const glm::dvec3 e = images[size_t(y) * cam.width + x];
                if (e.x < 0.05 * peak) continue;
                ++counted;
                raster = std::max(raster, std::abs(img.rgb.pixel(x, y)[1] / e.y - 1.0));
                rule = std::max(rule, std::abs(e.y / e.x - 1.0));
                point = std::max(point, std::abs(e.z / e.x - 1.0));
            }
        ASSERT_GT(counted, 50);
        EXPECT_LT(raster, 0.005);
        EXPECT_LT(rule, 0.005);
        EXPECT_LE(rule, previousRule);
        previousRule = rule;
        if (count == 1) {
            EXPECT_GT(point, 0.2);
        }
    }
}

// The sun's penumbra on the ground beside a box against the disc's exact visibility. A black map
// but for a disc sun of radius 0.03 rad toward towardSun (all of it L_hi: every map is a sun
// map), cut into `count` lights, at most `groups` maps (0: one per light), a Lambert ground
// square of half-side `ground` and a box 1 high,
// seen from above; hard shadows (the sun's PCSS in the concentrated loop). Per ground pixel the
// exact visibility is the fraction of the sun's pixels (weighted by L dOmega n.l) whose ray
// misses the box; the render's is the pixel over the fully lit ground's level. rms: over the
// pixels in the penumbra (either one strictly between 2 % and 98 %).
struct SunPenumbra {
    double rms = 0;
    int pixels = 0;
    RasterStats stats;
};
SunPenumbra sunPenumbraError(Context& ctx, int count, int groups, bool sunMaps, glm::dvec3 towardSun = {0.4, 0.8, 0.3},
                             float ground = 4.0f) {
    const glm::dvec3 sun = glm::normalize(towardSun);
    std::vector<std::pair<glm::dvec3, double>> sunPixels;  // direction, L dOmega
    const EnvMap map = discSunMap(sun, 0.03, sunPixels);
    for (auto& [d, w] : sunPixels) w *= d.y;  // x n.l on the ground
    const std::vector<Light> lights = lightsOf(map, count);
    const glm::dvec3 lo(-0.5, 0, -0.5), hi(0.5, 1, 0.5);
    const Scene scene = sceneOf({square({0, 0, 0}, {0, 1, 0}, ground), box(glm::vec3(lo), glm::vec3(hi))},
                                Material{glm::vec3(0.8f), 1.0f, 0.0f, 0.0f});
    const Camera cam = lookAt({0, 8, 0.01}, {0, 0, 0}, 128, 128, 40);
    RasterOptions ro;
    ro.sunMaps = sunMaps;
    ro.softShadows = false;  // the sun's PCSS in the concentrated loop
    ro.shadowResolution = 256;
    ro.shadowGroups = groups;
    SunPenumbra out;
    const RasterImage img = renderWith(ctx, ro, scene, map, lights, cam, &out.stats);
    std::vector<std::pair<double, double>> px;  // exact, rendered (unnormalised)
    double lit = 0;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const auto p = groundPointSeen(cam, x, y, lo, hi, 1e-3);
            if (!p) continue;
            double open = 0, all = 0;
            for (const auto& [d, w] : sunPixels) {
                all += w;
                if (hitBox(*p, d, lo, hi) < 0) open += w;
            }
            px.emplace_back(open / all, img.rgb.pixel(x, y)[1]);
            lit = std::max(lit, double(img.rgb.pixel(x, y)[1]));
        }
    double sq = 0;
    for (const auto& [exact, value] : px) {
        const double vis = value / lit;
        if ((exact <= 0.02 || exact >= 0.98) && (vis <= 0.02 || vis >= 0.98)) continue;
        sq += (vis - exact) * (vis - exact);
        ++out.pixels;
    }
    out.rms = std::sqrt(sq / std::max(out.pixels, 1));
    return out;
}

// The sun's shadow comes from the concentrated loop's finer maps (raster_impl.h SunShadowState: 3072^2
// here, against the ordinary maps' 256^2) and follows the disc's visibility: within 0.03 (a
// kernel of each map's L_hi points passes, PCSS's rotated disc of 24 taps would not), and
// without the sun maps (RasterOptions::sunMaps, the loop reading the ordinary maps) at least
// 15 % higher.
TEST_F(SplitSumRender, sunsShadowComesFromTheFinerSunMapsAndFollowsTheDiscsVisibility) {
    const SunPenumbra fine = sunPenumbraError(ctx(), 4, 0, true), coarse = sunPenumbraError(ctx(), 4, 0, false);
    EXPECT_EQ(fine.stats.sunResolution, 3072);
    EXPECT_EQ(fine.stats.sunMapsDrawn, 4);
    EXPECT_EQ(coarse.stats.sunResolution, 0);
    EXPECT_EQ(coarse.stats.sunMapsDrawn, 0);
    EXPECT_GT(fine.pixels, 100);
    EXPECT_GT(coarse.pixels, 100);
    EXPECT_LT(fine.rms, 0.03);
    EXPECT_GT(coarse.rms, 1.15 * fine.rms);
}

// More lights than maps: pieces of the sun share a map (as at 256 lights in 64 maps), whose
// penumbra must still be the disc's, not that of its largest piece: within 0.025, which PCSS's
// disc kernel fails both with the pieces' radius taken together and with the largest piece's.
// Under a low sun (elevation 27 degrees) the box's long shadow still follows the disc's
// visibility, whatever the ground's extent: PCSS's blocker search starts at the nearest depth of
// anything drawn into the map (RasterShadow.penumbra.y), not at the map's near plane, which a
// wide ground pulls far toward the light. Searching from the near plane, the search found the
// box's top beside its base, and the penumbra came out too wide, the wider the ground (4 against
// 20: the same scene but for ground beyond the shadow). Bound 0.022, and the two within 0.002,
// which the near-plane search fails.
TEST_F(SplitSumRender, sunsPenumbraUnderALowSunDoesNotWidenWithTheGroundsExtent) {
    const glm::dvec3 lowSun(0.8, 0.45, 0.3);
    const SunPenumbra small = sunPenumbraError(ctx(), 4, 0, true, lowSun, 4.0f), wide = sunPenumbraError(ctx(), 4, 0, true, lowSun, 20.0f);
    EXPECT_GT(small.pixels, 200);
    EXPECT_GT(wide.pixels, 200);
    EXPECT_LT(small.rms, 0.022);
    EXPECT_LT(wide.rms, 0.022);
    EXPECT_LT(std::abs(wide.rms - small.rms), 0.002);
}

TEST_F(SplitSumRender, sunPiecesSharingAMapCastTheWholeDiscsPenumbra) {
    const SunPenumbra shared = sunPenumbraError(ctx(), 16, 4, true);
    const SunPenumbra standIn = sunPenumbraError(ctx(), 16, 0, false);
    EXPECT_EQ(shared.stats.shadowMaps, 4);
    EXPECT_GT(shared.pixels, 100);
    EXPECT_LT(shared.rms, 0.025);
    // Without the sun maps the ordinary maps stand in, each sun map's record naming its ordinary
    // layer, and each still reads its own kernel (a kernel looked up by layer would fail the bound:
    // 7 of the 16 maps are the sun's, not all among the first 7 layers).
    EXPECT_EQ(standIn.stats.sunResolution, 0);
    EXPECT_LT(standIn.rms, 0.049);
}

}  // namespace
}  // namespace envlight::gpu
