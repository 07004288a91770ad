// What a raster pixel stands for (RasterOptions::pixelFilter): the box filter averages a shadow
// edge over the pixel, while pixel centres and plain MSAA (shading once per pixel) give either
// side; and the background, the map's bilinear lookup in each pixel's direction.

#include <gtest/gtest.h>
#include <algorithm>
#include <cmath>
#include <utility>
#include <glm/geometric.hpp>
#include "core/frame.h"
#include "core/image/map_filter.h"
#include "core/lights/light_test_util.h"
#include "core/scene/scene.h"
#include "gpu/raster/raster.h"
#include "gpu/raster/raster_test_util.h"
#include "gpu/vk/test_context.h"

namespace envlight::gpu {
namespace {

using namespace rastertest;

// An axis-aligned rectangle at height y over [x0, x1] x [z0, z1], facing +Y.
Mesh rectangle(double y, double x0, double x1, double z0, double z1) {
    Mesh m;
    m.positions = {glm::vec3(x0, y, z0), glm::vec3(x1, y, z0), glm::vec3(x1, y, z1), glm::vec3(x0, y, z1)};
    m.normals.assign(4, glm::vec3(0, 1, 0));
    m.indices = {0, 1, 2, 0, 2, 3};
    return m;
}

// A white Lambert ground (y = 0) seen straight down, so that image x is world x (an affine map);
// one light from above, tilted along z only, and an occluder above the camera covering x >= xe:
// the shadow's edge is the world line x = xe, a vertical line in the image at a chosen sub-pixel
// offset f into column 16. Column 16's lit fraction is then exactly f. The box filter's 2x2
// pixel centres sit at x = 1/4 and 3/4 of the pixel, so it gives the lit share of those, within
// 1/4 of f; the edge's blur from the shadow map (2x2 PCF over texels 1/35 of a pixel) and the
// biases add a few hundredths. Pixel centres, and 4x MSAA shading once per pixel, give 0 or 1.
TEST_F(Render, boxFilterGivesTheLitFractionOfPixelsCutByAShadowEdge) {
    const int W = 32, c = 16;
    const Camera cam = lookAt({0, 4, 0}, {0, 0, 0}, W, W, 90, {0, 0, -1});
    const glm::dvec3 toLight = glm::normalize(glm::dvec3(0, 1, 0.2));
    const double lit = toLight.y;  // albedo 1, irradiance pi: radiance n . l
    const double slack = 0.04;
    // Pixel centres, 4x MSAA, box: one renderer each, for every edge offset.
    const std::pair<PixelFilter, int> configs[] = {{PixelFilter::Centre, 1}, {PixelFilter::Centre, 4}, {PixelFilter::Box, 1}};
    for (const auto& [filter, samples] : configs) {
        RasterOptions ro;
        ro.specular = false;
        ro.softShadows = false;
        ro.shadowResolution = 2048;
        ro.samples = samples;
        ro.pixelFilter = filter;
        RasterRenderer r(ctx(), ro);
        r.setLights({pointLight(toLight, kPi)});
        r.setCamera(cam);
        const bool box = filter == PixelFilter::Box;
        for (const double f : {0.1, 0.3, 0.45, 0.7, 0.9}) {
            // Where the edge meets the ground: the ray through image x = c + f.
            const glm::dvec3 d = cameraRayDirection(cam, c + f, 0.5 * W);
            const double xe = cam.eye.x + (-cam.eye.y / d.y) * d.x;
            r.setScene(sceneOf({rectangle(0, -6, 6, -6, 6), rectangle(5, xe, 6.5, -7, 7)}));
            const RasterImage img = r.render();
            EXPECT_EQ(r.stats().supersample, box ? 2 : 1);
            for (int y = 4; y < W - 4; ++y) {
                auto fraction = [&](int x) { return img.rgb.pixel(x, y)[0] / lit; };
                ASSERT_NEAR(fraction(c - 1), 1.0, slack) << "f " << f << " row " << y;
                ASSERT_NEAR(fraction(c + 1), 0.0, slack) << "f " << f << " row " << y;
                if (box) {
                    ASSERT_NEAR(fraction(c), 0.5 * ((f > 0.25) + (f > 0.75)), slack) << "f " << f << " row " << y;
                    ASSERT_NEAR(fraction(c), f, 0.25 + slack) << "f " << f << " row " << y;
                } else {
                    // The centre, at 0.5, is lit where the edge lies past it.
                    ASSERT_NEAR(fraction(c), f > 0.5 ? 1.0 : 0.0, slack) << "f " << f << " row " << y << " samples " << samples;
                }
            }
        }
    }
}

// The box filter is the pixel-centre renderer at twice the size, each 2x2 block averaged: the
// same image to float rounding, shadows (soft ones too), background and coverage alike.
TEST_F(Render, boxFilterIsTheMeanOfTwoByTwoPixelCentresAtTwiceTheSize) {
    const Scene scene = sceneOf({rectangle(0, -6, 6, -6, 6), rectangle(1.5, -1, 1, -1, 1)});
    EnvMap map = testutil::constantMap(32, 16, 0.5f);
    map.pixel(5, 3)[0] = 400.0f;  // a sun: PCSS maps of the concentrated part
    const Light sun = pointLight(glm::normalize(glm::dvec3(0.3, 1, 0.2)), 3.0);
    for (const bool soft : {false, true}) {
        RasterOptions ro;
        ro.softShadows = soft;
        ro.groundTiles = false;  // screen tiles of 16 pixels would group the two images' pixels differently
        ro.pixelFilter = PixelFilter::Box;
        RasterRenderer box(ctx(), ro);
        ro.pixelFilter = PixelFilter::Centre;
        RasterRenderer centre(ctx(), ro);
        const Camera cam = lookAt({3, 4, 5}, {0, 0, 0}, 24, 16, 50);
        Camera twice = cam;
        twice.width *= 2;
        twice.height *= 2;
        for (RasterRenderer* r : {&box, &centre}) {
            r->setScene(scene);
            r->setEnvironment(map);
            r->setLights({sun});
        }
        box.setCamera(cam);
        centre.setCamera(twice);
        const RasterImage b = box.render(), c = centre.render();
        ASSERT_EQ(b.rgb.width, cam.width);
        ASSERT_EQ(b.rgb.height, cam.height);
        for (int y = 0; y < cam.height; ++y)
            for (int x = 0; x < cam.width; ++x) {
                for (int k = 0; k < 3; ++k) {
                    const float want = 0.25f * (c.rgb.pixel(2 * x, 2 * y)[k] + c.rgb.pixel(2 * x + 1, 2 * y)[k] +
                                                c.rgb.pixel(2 * x, 2 * y + 1)[k] + c.rgb.pixel(2 * x + 1, 2 * y + 1)[k]);
                    ASSERT_NEAR(b.rgb.pixel(x, y)[k], want, 1e-5f * std::max(1.0f, want)) << x << " " << y << " soft " << soft;
                }
                const size_t w2 = size_t(twice.width);
                const float a = 0.25f * (c.alpha[2 * y * w2 + 2 * x] + c.alpha[2 * y * w2 + 2 * x + 1] +
                                         c.alpha[(2 * y + 1) * w2 + 2 * x] + c.alpha[(2 * y + 1) * w2 + 2 * x + 1]);
                ASSERT_EQ(b.alpha[size_t(y) * cam.width + x], a);
            }
    }
}

// The spread (max - min) per channel of the four texels bilinearRadiance (core/image/map_filter.h) reads.
glm::dvec3 lookupSpread(const EnvMap& map, double theta, double phi) {
    const int x0 = int(std::floor(phi / kTwoPi * map.width - 0.5)), y0 = int(std::floor(theta / kPi * map.height - 0.5));
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            const float* p = map.pixel(((x0 + i) % map.width + map.width) % map.width, std::clamp(y0 + j, 0, map.height - 1));
            lo = glm::min(lo, glm::dvec3(p[0], p[1], p[2]));
            hi = glm::max(hi, glm::dvec3(p[0], p[1], p[2]));
        }
    return hi - lo;
}

// Every background pixel is the map's bilinear lookup in the direction of the pixel-centre camera
// ray (cameraRayDirection), across the phi seam and at both poles. Tolerance, per channel, in
// units of the four texels' spread s: the device's bilinear weights are quantized to
// subTexelPrecisionBits b (error 2^-b s per axis, 2^(1-b) s for both); and the shader's float
// direction (a few ulp, acos/atan to ~1e-5 rad, amplified by 1 / sin(theta) in phi) moves the
// lookup by 1e-5 / sin(theta) rad, i.e. that times max(W / 2 pi, H / pi) texels, each texel moving
// the value by at most s. Pixels within 0.6 degrees of a pole (sin(theta) < 0.01) are skipped:
// there phi is undefined. Nearest texels would miss by up to s / 2.
TEST_F(Render, backgroundPixelsAreTheMapsBilinearLookupInTheirDirection) {
    const int W = 32, H = 16;
    EnvMap map = constantMap(W, H, 0);
    for (int v = 0; v < H; ++v)
        for (int u = 0; u < W; ++u) {
            float* p = map.pixel(u, v);
            p[0] = float(u + 1), p[1] = float(v + 1), p[2] = float((u * 7 + v * 3) % 11);
        }
    // Geometry only far behind every camera.
    const Scene scene = sceneOf({square({-500, 5, 300}, {0, 1, 0}, 0.01f)});
    RasterOptions ro;
    ro.shadowResolution = 64;
    RasterRenderer r(ctx(), ro);
    r.setScene(scene);
    r.setEnvironment(map);
    r.setLights({pointLight({0, 1, 0}, 1.0)});
    const double weightError = std::ldexp(1.0, 1 - int(ctx().props.limits.subTexelPrecisionBits));
    const double texelsPerRadian = std::max(W / kTwoPi, H / kPi);
    const Camera cams[] = {lookAt({0, 5, 0}, {0, 5, -1}, 64, 48, 90),                // the phi seam at -Z
                           lookAt({0, 5, 0}, {1, 5, 0.2}, 64, 48, 120),              // +X, wide
                           lookAt({0, 5, 0}, {0.01, 6, 0}, 48, 48, 100, {0, 0, -1}),  // the zenith pole
                           lookAt({0, 5, 0}, {0.3, 4, 0.1}, 48, 48, 60, {0, 0, 1})};  // down, toward -Y
    int checked = 0, between = 0;
    for (const Camera& cam : cams) {
        r.setCamera(cam);
        const RasterImage img = r.render();
        for (int y = 0; y < cam.height; ++y)
            for (int x = 0; x < cam.width; ++x) {
                ASSERT_EQ(img.alpha[size_t(y) * cam.width + x], 0.0f);
                double theta, phi;
                thetaPhiFromDirection(cameraRayDirection(cam, x + 0.5, y + 0.5), theta, phi);
                if (std::sin(theta) < 0.01) continue;
                const glm::dvec3 want = bilinearRadiance(map, directionFromThetaPhi(theta, phi)), spread = lookupSpread(map, theta, phi);
                const double moved = weightError + 1e-5 / std::sin(theta) * texelsPerRadian;
                const float* px = img.rgb.pixel(x, y);
                for (int k = 0; k < 3; ++k)
                    ASSERT_NEAR(px[k], want[k], spread[k] * moved + 1e-6 * std::abs(want[k]))
                        << x << "," << y << " channel " << k << " theta " << theta << " phi " << phi;
                ++checked;
                between += px[0] != std::round(px[0]);  // between two texels' values: not nearest
            }
    }
    EXPECT_GT(checked, 4 * 40 * 40);
    EXPECT_GT(between, checked / 2);
}

}  // namespace
}  // namespace envlight::gpu
