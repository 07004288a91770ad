// Ground tiles (RasterOptions::groundTiles, core/render/ground_tiles.h) change what the shading
// pass computes, not what it renders: with hard shadows the same image with and without them,
// up to the order of the sums, from above and from below the ground; with PCSS the same but for
// the taps' noise pattern on the ground (shade.frag turns each map's tap disk by its position
// among the maps looked up, and the tiles skip some). And they do cull.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "core/image/image_compare.h"
#include "core/sky.h"
#include "gpu/raster/raster.h"
#include "gpu/raster/raster_test_util.h"
#include "gpu/vk/test_context.h"

namespace envlight::gpu {
namespace {

using namespace rastertest;
using GroundTilesRender = GpuTest;

RasterImage renderOnce(Context& ctx, RasterOptions ro, bool tiles, const Scene& scene, const EnvMap& sky,
                       const std::vector<Light>& lights, const Camera& cam, RasterStats* stats = nullptr) {
    ro.groundTiles = tiles;
    return renderWith(ctx, ro, scene, sky, lights, cam, stats);
}

// The ground's table moves the image by its interpolation error: off where the tiles' images
// must match exactly; its own test is below.
RasterOptions hard512() {
    RasterOptions ro;
    ro.shadowResolution = 512;
    ro.softShadows = false;
    ro.groundTable = false;
    return ro;
}

struct Mode {
    const char* name;
    bool soft, softSun;
    double pcssMinShare = kDefaultPcssMinShare;  // 0: PCSS's reach for every map
};

// Summing 64 terms in another order moves a float result by a few ulps per term: 1e-5 of the
// image's own scale is a thousand times that, and a tenth of what a wrongly skipped light
// would change (each holds at least 1 % of the irradiance in these sets).
void expectSameImage(const RasterImage& a, const RasterImage& b, const char* what) {
    const ImageMetrics m = compareImages(a.rgb, b.rgb);
    float scale = 0, worst = 0;
    for (size_t i = 0; i < a.rgb.rgb.size(); ++i) {
        scale = std::max(scale, std::abs(a.rgb.rgb[i]));
        worst = std::max(worst, std::abs(a.rgb.rgb[i] - b.rgb.rgb[i]));
    }
    EXPECT_LT(m.relRmse, 1e-5) << what;
    EXPECT_LT(worst, 1e-4f * scale) << what;
    EXPECT_EQ(a.alpha, b.alpha) << what;
}

TEST_F(GroundTilesRender, defaultSceneRendersTheSameWithGroundTilesInEveryShadowMode) {
    const EnvMap sky = makeDefaultSky(256, 128);
    const Scene scene = makeDefaultScene();
    const std::vector<Light> lights = lightsOf(sky, 64);
    for (const Mode mode : {Mode{"hard", false, false}, Mode{"hard, soft sun", false, true}, Mode{"soft", true, false},
                            Mode{"soft, PCSS for every map", true, false, 0.0}}) {
        RasterOptions ro = hard512();
        ro.softShadows = mode.soft;
        ro.softConcentrated = mode.softSun;
        ro.pcssMinShare = mode.pcssMinShare;
        const Camera cam = defaultCamera(scene, 240, 136);
        RasterStats s;
        const RasterImage with = renderOnce(ctx(), ro, true, scene, sky, lights, cam, &s);
        const RasterImage without = renderOnce(ctx(), ro, false, scene, sky, lights, cam);
        if (mode.soft) {
            // Another noise pattern of the same 12 filter taps (the tap disks turn once per map
            // looked up), far smaller with the default share (few maps with PCSS) than with PCSS for
            // every map; bias 0 to within the noise. The bounds leave a wide margin over both.
            const ImageMetrics m = compareImages(without.rgb, with.rgb);
            EXPECT_LT(m.relRmse, 2e-3);
            EXPECT_LT(std::abs(m.bias), 1e-4);
            EXPECT_EQ(with.alpha, without.alpha);
        } else {
            expectSameImage(with, without, mode.name);
        }
        EXPECT_GT(s.groundSkipped, 0) << mode.name;  // the sky map has lights below the horizon
        if (mode.softSun) {
            EXPECT_GT(s.concentratedSoftMaps, 0);  // the sun's PCSS loop ran beside the lists
        }
        // Hard taps leave about half the ground's maps lit; PCSS reaches 64 texels further.
        EXPECT_GT(s.groundLit, mode.soft ? 0 : s.groundLookups / 2) << mode.name;
    }
}

// From below the plane the lights above are the ones skipped, and an object through the ground
// shadows both sides.
TEST_F(GroundTilesRender, aViewFromBelowTheGroundRendersTheSame) {
    const EnvMap sky = makeDefaultSky(128, 64);
    const Scene scene = sceneOf({square({0, 0, 0}, {0, 1, 0}, 6.0f), box({-0.5f, -1.0f, -0.5f}, {0.5f, 1.0f, 0.5f}, 1)});
    const std::vector<Light> lights = lightsOf(sky, 32);
    const Camera cam = lookAt({1.5, -3, 4}, {0, 0, 0}, 160, 96, 50);
    RasterStats s;
    const RasterImage with = renderOnce(ctx(), hard512(), true, scene, sky, lights, cam, &s);
    expectSameImage(with, renderOnce(ctx(), hard512(), false, scene, sky, lights, cam), "from below");
    EXPECT_GT(s.groundSkipped, 0);
}

// Random boxes on a ground, random cameras, hard shadows: what the tiles decide must never show.
// The trials also cover shadow groups (more lights than maps: a map's direction is not its
// lights'), 4x MSAA, a tilted ground away from the origin, and vertex normals tilted off the
// plane (the horizon test then keeps the lights just below it).
TEST_F(GroundTilesRender, randomScenesRenderTheSameWithGroundTiles) {
    const EnvMap sky = makeDefaultSky(128, 64);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    int64_t lit = 0, skipped = 0;
    const char* names[] = {"24 lights", "100 lights in 64 maps", "4x MSAA", "tilted ground", "tilted vertex normals"};
    for (int trial = 0; trial < 5; ++trial) {
        const glm::vec3 n = trial == 3 ? glm::normalize(glm::vec3(0.25f, 1.0f, -0.15f)) : glm::vec3(0, 1, 0);
        const glm::vec3 origin = trial == 3 ? glm::vec3(30.0f, 4.0f, -20.0f) : glm::vec3(0.0f);
        Mesh ground = square(origin, n, 8.0f);
        if (trial == 4)
            for (size_t i = 0; i < ground.normals.size(); ++i)
                ground.normals[i] = glm::normalize(n + glm::vec3(0.03f * (i % 2 ? 1.0f : -1.0f), 0.0f, 0.02f));
        std::vector<Mesh> meshes = {ground};
        for (int k = 0; k < 3 + trial % 3; ++k) {
            // Boxes above the plane (height along its normal), so it stays the ground.
            const glm::vec3 lo = origin + glm::vec3(4 * u(rng) - 2, 0.0f, 4 * u(rng) - 2) + n * (0.6f + 0.6f * u(rng));
            meshes.push_back(box(lo, lo + glm::vec3(0.2f + 0.6f * u(rng), 0.2f + u(rng), 0.2f + 0.6f * u(rng)), 1));
        }
        const Scene scene = sceneOf(meshes);
        const glm::dvec3 o(origin);
        const Camera cam = lookAt(o + glm::dvec3(6 * u(rng) - 3, 2.5 + 3 * u(rng), 4 + 2 * u(rng)),
                                  o + glm::dvec3(u(rng) - 0.5, 0, u(rng) - 0.5), 128, 80, 45);
        const std::vector<Light> lights = lightsOf(sky, trial == 1 ? 100 : 24);
        RasterOptions ro = hard512();
        if (trial == 2) ro.samples = 4;
        RasterStats s;
        const RasterImage with = renderOnce(ctx(), ro, true, scene, sky, lights, cam, &s);
        expectSameImage(with, renderOnce(ctx(), ro, false, scene, sky, lights, cam), names[trial]);
        lit += s.groundLit;
        skipped += s.groundSkipped;
        if (trial == 1) {
            EXPECT_EQ(s.shadowMaps, 64);
        }
    }
    EXPECT_GT(lit, 0);
    EXPECT_GT(skipped, 0);
}

// The ground's table (core/render/ground_lit.h) in place of the loop over the lit maps: the same
// image up to the table's interpolation error, in every shadow mode, from the default view and
// from one grazing the ground, for the default ground and rougher-than-kGroundLitMinAlpha shiny
// ones; a glossier ground keeps the loop.
TEST_F(GroundTilesRender, theGroundsTableRendersWhatTheLoopOverItsLitMapsRenders) {
    const EnvMap sky = makeDefaultSky(256, 128);
    const Scene scene = makeDefaultScene();
    const std::vector<Light> lights = lightsOf(sky, 64);
    const Camera grazing = lookAt({0.5, 0.35, 7}, {0, 0.2, -4}, 200, 112, 50);
    struct Ground {
        const char* name;
        float roughness, specular, metallic;
    };
    for (const Ground g : {Ground{"default ground", -1, 0, 0}, Ground{"shiny dielectric", 0.72f, 1.0f, 0.0f},
                           Ground{"rough metal", 0.8f, 1.0f, 1.0f}}) {
        Scene sc = scene;
        if (g.roughness >= 0) {
            sc.materials[0].roughness = g.roughness;
            sc.materials[0].specular = g.specular;
            sc.materials[0].metallic = g.metallic;
        }
        for (const Mode mode : {Mode{"hard", false, false}, Mode{"hard, soft sun", false, true}, Mode{"soft", true, false}}) {
            {
                const Camera* cam = &grazing;  // grazing: where the table's error is largest
                RasterOptions ro = hard512();
                ro.softShadows = mode.soft;
                ro.softConcentrated = mode.softSun;
                RasterStats s, t;
                const RasterImage loop = renderWith(ctx(), ro, sc, sky, lights, *cam, &s);
                ro.groundTable = true;
                const RasterImage table = renderWith(ctx(), ro, sc, sky, lights, *cam, &t);
                EXPECT_FALSE(s.groundTable);
                EXPECT_TRUE(t.groundTable) << mode.name;
                EXPECT_EQ(t.soft, mode.soft);
                const ImageMetrics m = compareImages(loop.rgb, table.rgb);
                float scale = 0, worst = 0;
                for (size_t i = 0; i < loop.rgb.rgb.size(); ++i) {
                    scale = std::max(scale, std::abs(loop.rgb.rgb[i]));
                    worst = std::max(worst, std::abs(loop.rgb.rgb[i] - table.rgb.rgb[i]));
                }
                // The bounds leave a margin over the table's interpolation error.
                EXPECT_LT(m.relRmse, 1e-3) << g.name << ", " << mode.name;
                EXPECT_LT(std::abs(m.bias), 5e-4) << g.name << ", " << mode.name;
                EXPECT_EQ(loop.alpha, table.alpha);
            }
        }
    }
    Scene glossy = scene;
    glossy.materials[0].roughness = 0.3f;
    RasterOptions ro = hard512();
    ro.groundTable = true;
    RasterStats s;
    renderWith(ctx(), ro, glossy, sky, lights, defaultCamera(scene, 120, 68), &s);
    EXPECT_FALSE(s.groundTable);
    EXPECT_GT(s.groundLit, 0);
}

}  // namespace
}  // namespace envlight::gpu
