// The raster renderer against what geometry and the light set say: furnace (a white Lambert
// plane under a constant map reflects its albedo, up to exactly the light set's irradiance error),
// multisampling, bad inputs and golden images of the default scene (shadows:
// raster_shadow_test.cpp; the background and the pixel filter: raster_pixel_filter_test.cpp).

#include <ImfRgbaFile.h>
#include <gtest/gtest.h>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <glm/geometric.hpp>
#include "core/frame.h"
#include "core/image/image_compare.h"
#include "core/reference/reference.h"
#include "core/render/shadow_setup.h"
#include "core/sky.h"
#include "gpu/raster/raster.h"
#include "gpu/raster/raster_test_util.h"
#include "gpu/vk/test_context.h"

namespace envlight::gpu {
namespace {

using namespace rastertest;

// ---------------------------------------------------------------------------------------------
// Furnace. Under a constant map of radiance 1, E_map(n) = pi for every normal, so a Lambert
// surface of albedo a reflects exactly a. With N lights the shader computes
// a / pi * E_l(n), E_l(n) = sum_i rgb_i max(0, n . l_i): the difference from a is exactly
// a |E_l(n) / pi - 1|, the light set's irradiance error at n, computed here in double. The
// plane is the only geometry and shadows are on, so this also proves there is no self-shadowing
// (acne) for lights at any angle, grazing ones included. Tolerance on top: 2e-5 relative for
// float accumulation over 256 lights.
TEST_F(Render, furnaceWhitePlaneReflectsItsAlbedoUpToTheLightSetsIrradianceError) {
    const EnvMap map = constantMap(64, 32, 1.0f);
    const float albedo = 0.8f;
    const glm::vec3 normals[] = {{0, 1, 0}, {0, -1, 0}, {1, 0, 0}, {0.3f, 0.5f, -0.8f}};
    for (const int n : {1, 4, 16, 64, 256}) {
        const std::vector<Light> lights = lightsOf(map, n);
        ASSERT_EQ(lights.size(), size_t(n));
        RasterOptions ro;
        ro.specular = false;
        ro.shadowResolution = 256;
        RasterRenderer r(ctx(), ro);
        r.setLights(lights);
        for (const glm::vec3& nf : normals) {
            const glm::dvec3 nd = glm::normalize(glm::dvec3(nf));
            r.setScene(sceneOf({square({0, 0, 0}, nf, 10.0f)}, Material{glm::vec3(albedo), 1.0f, 0.0f}));
            const glm::dvec3 up = std::abs(nd.y) > 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
            r.setCamera(lookAt(3.0 * nd, {0, 0, 0}, 32, 24, 30, up));
            const RasterImage img = r.render();
            double E = 0;
            for (const Light& l : lights) E += l.rgb[0] * std::max(0.0, glm::dot(nd, l.direction));
            const double expected = albedo * E / kPi;  // what N lights give
            const double lightSetError = albedo * std::abs(E / kPi - 1.0);
            for (size_t k = 0; k < img.alpha.size(); ++k) {
                ASSERT_EQ(img.alpha[k], 1.0f);
                for (int c = 0; c < 3; ++c) {
                    const double L = img.rgb.rgb[3 * k + size_t(c)];
                    ASSERT_NEAR(L, expected, 2e-5 * albedo) << "N=" << n << " normal " << nf.x << "," << nf.y << "," << nf.z;
                    ASSERT_NEAR(L, albedo, lightSetError + 2e-5 * albedo) << "N=" << n;
                }
            }
            if (n >= 64) {
                EXPECT_LT(lightSetError, 0.05 * albedo) << "N=" << n;  // and it converges
            }
        }
    }
}

// The same furnace with the lobe removed by the material instead of the renderer's switch: a
// pure Lambert material (Material::specular = 0, what MTL illum 0/1, Ks 0 0 0 and glTF
// specularFactor 0 load as) with specular shading on renders bit-identically to the specular-off
// render, so it reflects exactly its albedo up to the light set's irradiance error. The usual
// F0 = 0.04 coat on the same plane is brighter (its specular albedo; here the plane is seen at
// 0 degrees, where its Fresnel is smallest, and still adds > 1%).
TEST_F(Render, furnacePureLambertMaterialReflectsItsAlbedoWithSpecularShadingOn) {
    const EnvMap map = constantMap(64, 32, 1.0f);
    const float albedo = 0.8f;
    const std::vector<Light> lights = lightsOf(map, 64);
    Material lambert{glm::vec3(albedo), 0.3f, 0.0f, 0.0f}, coated = lambert;
    coated.specular = 1.0f;
    for (const glm::vec3& nf : {glm::vec3(0, 1, 0), glm::vec3(0.3f, 0.5f, -0.8f)}) {
        const glm::dvec3 nd = glm::normalize(glm::dvec3(nf));
        const glm::dvec3 up = std::abs(nd.y) > 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
        auto renderWith = [&](const Material& m, bool specular) {
            RasterOptions ro;
            ro.specular = specular;
            ro.shadowResolution = 256;
            RasterRenderer r(ctx(), ro);
            r.setLights(lights);
            r.setScene(sceneOf({square({0, 0, 0}, nf, 10.0f)}, m));
            r.setCamera(lookAt(3.0 * nd, {0, 0, 0}, 32, 24, 30, up));
            return r.render();
        };
        const RasterImage on = renderWith(lambert, true), off = renderWith(lambert, false);
        const RasterImage coat = renderWith(coated, true);
        EXPECT_EQ(on.rgb.rgb, off.rgb.rgb);
        double E = 0;
        for (const Light& l : lights) E += l.rgb[0] * std::max(0.0, glm::dot(nd, l.direction));
        const double lightSetError = albedo * std::abs(E / kPi - 1.0);
        double sumLambert = 0, sumCoat = 0;
        for (size_t k = 0; k < on.alpha.size(); ++k) {
            ASSERT_EQ(on.alpha[k], 1.0f);
            for (int c = 0; c < 3; ++c) ASSERT_NEAR(on.rgb.rgb[3 * k + size_t(c)], albedo, lightSetError + 2e-5 * albedo);
            sumLambert += on.rgb.rgb[3 * k], sumCoat += coat.rgb.rgb[3 * k];
        }
        EXPECT_GT(sumCoat, 1.01 * sumLambert);
    }
}

// ---------------------------------------------------------------------------------------------
// Golden images of the default scene (160x90, builtin sky 256x128, shadow maps 512; pixel centres
// and the nearest background texel, as they were made). Compared
// by relative RMSE over all pixels (image_compare.h). Tolerances: lavapipe renders these
// bit-identically run to run; another driver or GPU differs by interpolation and texture-filter
// precision (Vulkan only requires 4 bits of sub-texel precision for the bilinear PCF weights,
// lavapipe uses 8), transcendental functions (acos/atan/pow to a few ulp) and the rare coverage
// flip of a silhouette pixel. Such differences average out over the frame to well under 1e-3
// relative RMSE; 2e-3 still catches any real change (one light lost moves it by ~1e-2, a
// shadow-bias change by several 1e-3). ENVLIGHT_UPDATE_GOLDEN=1 rewrites the files instead of
// comparing (never set in a normal run).
// Goldens are stored as half-float RGB (ZIP): half's 2^-11 relative rounding (RMS ~3e-4) is well
// below the tolerance and the files stay small.
void writeHalfExr(const std::string& path, const EnvMap& img) {
    std::vector<Imf::Rgba> px(img.pixelCount());
    for (size_t k = 0; k < px.size(); ++k) px[k] = Imf::Rgba(img.rgb[3 * k], img.rgb[3 * k + 1], img.rgb[3 * k + 2], 1.0f);
    Imf::RgbaOutputFile out(path.c_str(), img.width, img.height, Imf::WRITE_RGB, 1.0f, Imath::V2f(0, 0), 1.0f,
                            Imf::INCREASING_Y, Imf::ZIP_COMPRESSION);
    out.setFrameBuffer(px.data(), 1, size_t(img.width));
    out.writePixels(img.height);
}

struct GoldenCase {
    const char* file;
    Method method;
    int count;
    bool soft;
    bool splitSum = true;  // false: the lights' specular (RasterOptions::splitSum)
};

TEST_F(Render, defaultSceneMatchesGoldenImages) {
    const std::filesystem::path dir = std::filesystem::path(ENVLIGHT_TEST_DATA).parent_path() / "golden";
    const bool update = std::getenv("ENVLIGHT_UPDATE_GOLDEN") && std::string(std::getenv("ENVLIGHT_UPDATE_GOLDEN")) == "1";
    const EnvMap sky = makeDefaultSky(256, 128);
    const Scene scene = makeDefaultScene();
    const GoldenCase cases[] = {{"default_median_16.exr", Method::MedianCut, 16, true},
                                {"default_variance_64.exr", Method::Variance, 64, true},
                                {"default_variance_256_hard.exr", Method::Variance, 256, false},
                                {"default_variance_64_lights.exr", Method::Variance, 64, true, false}};
    for (const GoldenCase& gc : cases) {
        RasterOptions ro;
        ro.shadowResolution = 512;
        ro.softShadows = gc.soft;
        ro.splitSum = gc.splitSum;
        ro.pixelFilter = PixelFilter::Centre;  // as the goldens were made
        ro.bilinearBackground = false;
        RasterRenderer r(ctx(), ro);
        r.setScene(scene);
        r.setEnvironment(sky);
        r.setLights(lightsOf(sky, gc.count, gc.method));
        r.setCamera(defaultCamera(scene, 160, 90));
        const RasterImage img = r.render();
        const std::string path = (dir / gc.file).string();
        if (update) {
            std::filesystem::create_directories(dir);
            writeHalfExr(path, img.rgb);
            std::printf("updated %s\n", path.c_str());
            continue;
        }
        ASSERT_TRUE(std::filesystem::exists(path)) << path << " missing: run with ENVLIGHT_UPDATE_GOLDEN=1";
        const RgbaImage golden = readExrRgba(path);
        ASSERT_EQ(golden.rgb.width, img.rgb.width);
        ASSERT_EQ(golden.rgb.height, img.rgb.height);
        const ImageMetrics m = compareImages(golden.rgb, img.rgb);
        EXPECT_LT(m.relRmse, 2e-3) << gc.file << ": PSNR " << m.psnr << ", bias " << m.bias;
        EXPECT_LT(std::abs(m.bias), 1e-3) << gc.file;
    }
}

// 4x MSAA resolves to the single-sample value inside surfaces (the shading is per pixel) and to
// a blend of the two sides on silhouettes.
TEST_F(Render, multisampledRenderMatchesSingleSampleInsideSurfacesAndBlendsEdges) {
    const Scene scene = sceneOf({square({0, 0, 0}, {0, 1, 0}, 4.0f), box({-1, 1, -1}, {1, 2, 1})});
    const Camera cam = lookAt({0.5, 9, 7}, {0, 0, 0}, 96, 72, 50);
    RasterImage img[2];
    for (int k = 0; k < 2; ++k) {
        RasterOptions ro;
        ro.samples = k ? 4 : 1;
        ro.shadowResolution = 256;
        RasterRenderer r(ctx(), ro);
        r.setScene(scene);
        r.setLights({pointLight({0.5, 1, 0.3}, kPi)});
        r.setCamera(cam);
        img[k] = r.render();
    }
    int same = 0, blended = 0;
    for (size_t p = 0; p < img[0].alpha.size(); ++p) {
        const float a = img[1].alpha[p];
        ASSERT_GE(a, 0.0f);
        ASSERT_LE(a, 1.0f);
        if (a > 0.0f && a < 1.0f) ++blended;  // a silhouette against the background
        same += img[0].rgb.rgb[3 * p] == img[1].rgb.rgb[3 * p];
    }
    EXPECT_GT(same, int(img[0].alpha.size()) * 3 / 4);
    EXPECT_GT(blended, 10);
}

TEST_F(Render, rejectsEmptyLightSetsAndScenesWithoutTriangles) {
    RasterRenderer r(ctx());
    EXPECT_THROW(r.setLights({}), std::invalid_argument);
    Scene empty;
    empty.source = "empty";
    empty.meshes.push_back(Mesh{});
    empty.materials = {Material{}};
    EXPECT_THROW(r.setScene(empty), InputError);
    EXPECT_THROW(r.render(), std::logic_error);
}

}  // namespace
}  // namespace envlight::gpu
