// The raster renderer and the Monte Carlo reference agree where they must: one tiny light
// source, no occlusion. Then the reference integrates f cos over one map pixel and the raster
// evaluates f cos at that pixel's centre times the pixel's irradiance: the same number up to
// the midpoint rule over a 0.35-degree pixel and the reference's sampling noise. This pins the
// shared conventions end to end: camera rays, the lat-long frame, light units, the Lambert +
// GGX terms, the two-sided and geometric-horizon rules, colour channels and the geometry mask.
#include <gtest/gtest.h>

#include <cmath>

#include "core/frame.h"
#include "core/image/image_compare.h"
#include "core/lights/lights.h"
#include "core/reference/reference.h"
#include "core/reference/reference_test_util.h"
#include "core/lights/sat.h"
#include "gpu/raster/raster.h"
#include "gpu/vk/test_context.h"

namespace envlight::gpu {
namespace {

using RasterVsReference = GpuTest;

// One coloured map pixel lighting a sphere, the raster's of material m, the reference's of
// material mRef. agree: the two must match within the tolerance below; else they must differ by
// more than 10 times it.
void onePixelLight(Context& context, const Material& m, const Material& mRef, bool agree) {
    // Map: black but for one pixel in direction ~(0.3, 0.4, 1) (the camera's side), coloured,
    // with radiance 1 / dOmega so that its irradiance at normal incidence is (1, 0.7, 0.4).
    const int W = 1024, H = 512;
    EnvMap map;
    map.width = W, map.height = H;
    map.rgb.assign(size_t(W) * H * 3, 0.0f);
    double theta, phi;
    thetaPhiFromDirection(glm::normalize(glm::dvec3(0.3, 0.4, 1.0)), theta, phi);
    const int u0 = int(phi / kTwoPi * W), v0 = int(theta / kPi * H);
    const double L = 1.0 / pixelSolidAngleExact(v0, W, H);
    float* p = map.pixel(u0, v0);
    p[0] = float(L), p[1] = float(0.7 * L), p[2] = float(0.4 * L);
    const SummedAreaTable sat = buildSatFast(map);
    const std::vector<Light> lights = computeLights(sat, {Box{0, 0, W, H}});
    ASSERT_EQ(lights.size(), 1u);

    // A convex sphere alone: nothing occludes it but its own geometric horizon.
    const Scene scene = testutil::sceneOf({testutil::flatSphere({0, 0, 0}, 1.0, 32, 64)}, {m});
    Camera cam;
    cam.eye = {0, 0, 4};
    cam.target = {0, 0, 0};
    cam.width = 64, cam.height = 48;
    cam.fovYDegrees = 35;

    RasterOptions ro;
    ro.shadows = false;  // exact for a convex object alone; shadow maps are tested elsewhere
    RasterRenderer raster(context, ro);
    raster.setScene(scene);
    raster.setEnvironment(map);
    raster.setLights(lights);
    raster.setCamera(cam);
    const RasterImage r = raster.render();

    const Scene refScene = testutil::sceneOf(scene.meshes, {mRef});
    const ReferenceRenderer mc(refScene, map);  // keeps a reference to the scene
    ReferenceOptions o;
    o.spp = 256;
    o.estimator = Estimator::Light;
    o.seed = 1;
    const ReferenceImage a = mc.render(cam, o);
    o.seed = 2;
    const ReferenceImage b = mc.render(cam, o);

    ASSERT_EQ(r.alpha, a.alpha) << "the two renderers see different pixels";
    std::vector<uint8_t> mask(a.alpha.size());
    for (size_t i = 0; i < mask.size(); ++i) mask[i] = a.alpha[i] > 0.5f;
    // Reference noise from two seeds: E|A - B|^2 = 2 E|A - truth|^2.
    const double noise = compareImages(a.rgb, b.rgb, mask).relRmse / std::sqrt(2.0);
    // Midpoint rule over a pixel of side d = pi / 512: relative error <= d^2 / 24 * max |g''| / g.
    // g is led by GGX D (alpha = 0.25): with q = sin^2 t + alpha^2 cos^2 t, ln D = c - 2 ln q has
    // |(ln D)'| <= 2 / alpha in t = theta_h, so <= 1 / alpha in l (theta_h moves half as fast),
    // and (ln D)'' is of the same order squared; |g''| / g <= |(ln g)''| + (ln g)'^2, bounded
    // generously (a factor 8 over the leading terms) by (4 / alpha)^2 = 256: 256 d^2 / 24 = 4e-4.
    const double d = kPi / H;
    const double midpoint = 256.0 * d * d / 24.0;
    const ImageMetrics e = compareImages(a.rgb, r.rgb, mask);
    const double tolerance = 5.0 * noise + midpoint;
    if (agree) {
        EXPECT_LT(e.relRmse, tolerance) << "noise " << noise;
        EXPECT_LT(std::fabs(e.bias), tolerance);
    } else {
        EXPECT_GT(e.relRmse, 10.0 * tolerance) << "noise " << noise;
    }
}

TEST_F(RasterVsReference, singleBrightPixelLightsAGlossySphereAlikeInBothRenderers) {
    const Material m{glm::vec3(0.9f, 0.6f, 0.3f), 0.5f, 0.5f, 1.0f};  // roughness, metallic, specular
    onePixelLight(ctx(), m, m, true);
}

// A pure Lambert material (specular 0: no GGX lobe in either renderer) agrees as well; and the
// comparison can tell: the same raster image against the reference's sphere with the usual
// F0 = 0.04 coat (a sharp highlight at roughness 0.3) is off by more than 10x the tolerance.
TEST_F(RasterVsReference, pureLambertSphereLitByOnePixelAlikeInBothRenderers) {
    const Material m{glm::vec3(0.9f, 0.6f, 0.3f), 0.3f, 0.0f, 0.0f}, coated{m.baseColor, 0.3f, 0.0f, 1.0f};
    onePixelLight(ctx(), m, m, true);
    onePixelLight(ctx(), m, coated, false);
}

}  // namespace
}  // namespace envlight::gpu
