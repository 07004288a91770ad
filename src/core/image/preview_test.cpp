// Preview rendering and atomic PNG writing (decoded back with stb_image).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/lights/cuts.h"
#include "core/frame.h"
#include "core/io/image_io.h"
#include "core/lights/light_test_util.h"
#include "core/lights/lights.h"
#include "core/image/preview.h"
#include "core/lights/sat.h"
#include "core/sky.h"

#include "core/io/stb.h"

namespace envlight {
namespace {

namespace fs = std::filesystem;

struct TempDir {
    fs::path path;
    TempDir() {
        path = fs::temp_directory_path() / ("envlight-preview-test-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                            "-" + std::to_string(reinterpret_cast<uintptr_t>(this)));
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    size_t entries() const { return size_t(std::distance(fs::directory_iterator(path), fs::directory_iterator())); }
};

std::vector<Light> skyLights(const EnvMap& map, int n) {
    const SummedAreaTable sat = buildSatReference(map);
    PartitionOptions o;
    o.method = Method::Variance;
    o.count = n;
    return computeLights(sat, partitionMap(sat, o).leaves);
}

bool hasColor(const Rgb8Image& img, int x, int y, const uint8_t* c) {
    const uint8_t* p = img.at(x, y);
    return p[0] == c[0] && p[1] == c[1] && p[2] == c[2];
}

TEST(Preview, autoExposureMapsThePercentileToTheTarget) {
    EXPECT_DOUBLE_EQ(autoExposure(testutil::constantMap(16, 8, 2.0f), 0.95, 0.8), 0.4);
    EXPECT_DOUBLE_EQ(autoExposure(testutil::blackMap(16, 8)), 1.0);
    // Mostly black: the percentile is 0, so the brightest pixel sets the exposure.
    EXPECT_NEAR(autoExposure(testutil::hotPixelMap(16, 8, 3, 3, 10, 10, 10), 0.95, 0.5), 0.05, 1e-7);
    // A constant map renders at sRGB(0.8) = 231.
    PreviewOptions o;
    o.drawRegions = o.drawLights = false;
    const Rgb8Image img = renderPreview(testutil::constantMap(16, 8, 2.0f), {}, o);
    EXPECT_EQ(img.at(5, 5)[0], 231);
}

TEST(Preview, drawsRegionBoundariesAndLightMarkers) {
    const EnvMap map = makeDefaultSky(128, 64);
    const std::vector<Light> lights = skyLights(map, 8);
    PreviewOptions o;
    o.drawLights = false;
    const Rgb8Image lines = renderPreview(map, lights, o);
    ASSERT_EQ(lines.width, 128);
    ASSERT_EQ(lines.height, 64);
    int boundary = 0;
    for (const Light& l : lights) {
        if (l.region.x0 > 0) {
            for (int y = l.region.y0; y < l.region.y1; ++y) boundary += hasColor(lines, l.region.x0, y, o.regionColor);
        }
        if (l.region.y0 > 0) {
            EXPECT_TRUE(hasColor(lines, l.region.x1 - 1, l.region.y0, o.regionColor));
        }
    }
    EXPECT_GT(boundary, 64);
    // The interior of a region (away from its left/top edge) is the map, not a line.
    int interior = 0;
    for (const Light& l : lights)
        if (l.region.width() > 2 && l.region.height() > 2) interior += hasColor(lines, l.region.x0 + 1, l.region.y0 + 1, o.regionColor);
    EXPECT_EQ(interior, 0);

    o.drawLights = true;
    const Rgb8Image marked = renderPreview(map, lights, o);
    for (const Light& l : lights) {
        const int x = int(l.phi / kTwoPi * 128), y = int(l.theta / kPi * 64);
        EXPECT_TRUE(hasColor(marked, x, y, l.luminance > 0 ? o.lightColor : o.darkLightColor)) << x << "," << y;
    }
}

TEST(Preview, markerWrapsAcrossTheSeam) {
    const EnvMap map = testutil::hotPixelMap(64, 32, 0, 16);
    const std::vector<Light> lights = skyLights(map, 1);
    PreviewOptions o;
    o.drawRegions = false;
    const Rgb8Image img = renderPreview(map, lights, o);
    EXPECT_TRUE(hasColor(img, 0, 16, o.lightColor));
    EXPECT_TRUE(hasColor(img, 63, 16, o.lightColor));  // arm of the cross on the far side
    EXPECT_TRUE(hasColor(img, 61, 16, o.lightColor));
}

TEST(Preview, largeMapsAreReducedByAnIntegerFactor) {
    const EnvMap map = makeDefaultSky(300, 150);
    PreviewOptions o;
    o.maxWidth = 128;
    const Rgb8Image img = renderPreview(map, skyLights(map, 4), o);
    EXPECT_EQ(img.width, 100);  // factor 3
    EXPECT_EQ(img.height, 50);
}

TEST(ImageIo, pngRoundTripsThroughStbImage) {
    TempDir dir;
    Rgb8Image img(7, 5);
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 7; ++x) img.set(x, y, uint8_t(x * 30), uint8_t(y * 50), uint8_t(x * y));
    const std::string path = (dir.path / "a.png").string();
    writePng(path, img);
    int w = 0, h = 0, n = 0;
    unsigned char* px = stbi_load(path.c_str(), &w, &h, &n, 3);
    ASSERT_NE(px, nullptr);
    EXPECT_EQ(w, 7);
    EXPECT_EQ(h, 5);
    EXPECT_TRUE(std::equal(img.pixels.begin(), img.pixels.end(), px));
    stbi_image_free(px);
    EXPECT_EQ(dir.entries(), 1u);  // no temporary left behind

    // RGBA, and overwriting an existing file.
    const std::vector<uint8_t> rgba = {255, 0, 0, 128, 0, 255, 0, 255};
    writePng(path, 2, 1, 4, rgba.data());
    px = stbi_load(path.c_str(), &w, &h, &n, 4);
    ASSERT_NE(px, nullptr);
    EXPECT_EQ(n, 4);
    EXPECT_TRUE(std::equal(rgba.begin(), rgba.end(), px));
    stbi_image_free(px);
    EXPECT_EQ(dir.entries(), 1u);
}

TEST(ImageIo, failedWriteThrowsOneLineAndLeavesNothing) {
    TempDir dir;
    Rgb8Image img(2, 2);
    const std::string bad = (dir.path / "missing" / "x.png").string();
    try {
        writePng(bad, img);
        FAIL() << "no exception";
    } catch (const OutputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(bad), std::string::npos) << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos);
    }
    // Renaming onto a directory fails after the temporary was written: it must be removed.
    fs::create_directories(dir.path / "d.png");
    EXPECT_THROW(writePng((dir.path / "d.png").string(), img), OutputError);
    EXPECT_EQ(dir.entries(), 1u);
    EXPECT_THROW(encodePng(0, 1, 3, img.pixels.data()), std::logic_error);
    EXPECT_THROW(encodePng(1, 1, 2, img.pixels.data()), std::logic_error);
    EXPECT_THROW(Rgb8Image(0, 3), std::logic_error);
}

}  // namespace
}  // namespace envlight
