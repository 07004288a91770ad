// The raster renderer's split-sum specular (core/scene/split_sum.h, shade.frag) against its plain
// C++ terms: a white furnace (a uniform map has no concentrated part, so the whole lobe comes
// from the prefiltered map, which is the constant itself at every level, times the BRDF table),
// and the switch back to the lights' specular.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include <glm/geometric.hpp>

#include "core/frame.h"
#include "core/reference/reference.h"
#include "core/scene/split_sum.h"
#include "core/sky.h"
#include "gpu/raster.h"
#include "gpu/raster_test_util.h"
#include "gpu/test_context.h"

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
    RasterRenderer r(context, ro);
    r.setScene(scene);
    r.setEnvironment(map);
    r.setLights(lights);
    r.setCamera(cam);
    return r.render();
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
    std::printf("sun shadow edge: %d pixels in the penumbra with split-sum, %d with the lights' specular\n", soft, hard);
    EXPECT_GT(soft, 2 * hard + 10);
}

}  // namespace
}  // namespace envlight::gpu
