#include "core/image/image_compare.h"

#include "core/io/output_file.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/lights/light_test_util.h"

namespace envlight {
namespace {

namespace fs = std::filesystem;

EnvMap gradient(int w, int h) {
    EnvMap m = testutil::constantMap(w, h, 0.0f);
    for (size_t i = 0; i < m.rgb.size(); ++i) m.rgb[i] = float(0.1 + 0.01 * double(i % 97));
    return m;
}

TEST(ImageCompare, identicalImagesHaveZeroErrorAndInfinitePsnr) {
    const EnvMap a = gradient(8, 6);
    const ImageMetrics m = compareImages(a, a);
    EXPECT_EQ(m.relRmse, 0.0);
    EXPECT_EQ(m.bias, 0.0);
    EXPECT_TRUE(std::isinf(m.psnr));
    EXPECT_EQ(m.pixels, 48);
}

TEST(ImageCompare, uniformScaleGivesRelRmseAndBiasEqualToTheScaleError) {
    // t = (1 + e) r: sum (t-r)^2 / sum r^2 = e^2, sum (t-r) / sum r = e,
    // MSE = e^2 mean(r^2), PSNR = 10 log10(max(r)^2 / MSE).
    const EnvMap r = gradient(8, 6);
    EnvMap t = r;
    const double e = 0.03;
    for (float& x : t.rgb) x = float(x * (1 + e));
    const ImageMetrics m = compareImages(r, t);
    EXPECT_NEAR(m.relRmse, e, 1e-6);
    EXPECT_NEAR(m.bias, e, 1e-6);
    double mean2 = 0, peak = 0;
    for (float x : r.rgb) mean2 += double(x) * x, peak = std::max(peak, double(x));
    mean2 /= double(r.rgb.size());
    EXPECT_NEAR(m.psnr, 10 * std::log10(peak * peak / (e * e * mean2)), 1e-3);
    EXPECT_DOUBLE_EQ(m.peak, peak);
    double rel = 0;
    for (float x : r.rgb) rel += e * e * double(x) * x / (double(x) * x + kRelMseEpsilon);
    EXPECT_NEAR(m.relMse, rel / double(r.rgb.size()), 1e-4 * rel / double(r.rgb.size()));
}

TEST(ImageCompare, maskLimitsTheMetricsToTheSelectedPixels) {
    const EnvMap r = gradient(4, 2);
    EnvMap t = r;
    t.pixel(0, 0)[0] += 100.0f;  // a huge error outside the mask
    std::vector<uint8_t> mask(8, 1);
    mask[0] = 0;
    const ImageMetrics m = compareImages(r, t, mask);
    EXPECT_EQ(m.relRmse, 0.0);
    EXPECT_EQ(m.pixels, 7);
    EXPECT_GT(compareImages(r, t).relRmse, 1.0);
}

TEST(ImageCompare, sizeMismatchIsAnError) {
    EXPECT_THROW(compareImages(gradient(4, 2), gradient(2, 4)), std::logic_error);
}

TEST(ImageCompare, rgbaExrRoundTripsColourAndAlphaExactly) {
    const fs::path dir = fs::temp_directory_path() / "envlight_compare_test";
    fs::create_directories(dir);
    const EnvMap r = gradient(5, 3);
    std::vector<float> alpha(15, 0.0f);
    alpha[3] = alpha[7] = 1.0f;
    writeExr((dir / "a.exr").string(), r, alpha);
    const RgbaImage back = readExrRgba((dir / "a.exr").string());
    EXPECT_EQ(back.rgb.rgb, r.rgb);
    EXPECT_EQ(back.alpha, alpha);
    writeExr((dir / "b.exr").string(), r, {});
    EXPECT_TRUE(readExrRgba((dir / "b.exr").string()).alpha.empty());
}

TEST(ImageCompare, failedWriteLeavesNoFile) {
    const fs::path dir = fs::temp_directory_path() / "envlight_compare_test" / "missing_dir";
    EXPECT_THROW(writeExr((dir / "x.exr").string(), gradient(2, 2), {}), OutputError);
    EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
}  // namespace envlight

namespace envlight {
namespace {

TEST(ImageCompare, brightestPixelsLeftOutAreTheCeilOfTheFractionWithinTheMask) {
    EnvMap r = testutil::constantMap(40, 25, 1.0f);  // 1000 pixels
    r.pixel(3, 4)[1] = 50.0f;                        // the glint
    r.pixel(7, 9)[0] = 20.0f;                        // second brightest (Y weights R less)
    std::vector<uint8_t> all = withoutBrightestPixels(r, {}, 0.001);
    EXPECT_EQ(std::count(all.begin(), all.end(), 0), 1);
    EXPECT_EQ(all[size_t(4 * 40 + 3)], 0);
    std::vector<uint8_t> two = withoutBrightestPixels(r, {}, 0.0015);  // ceil(1.5) = 2
    EXPECT_EQ(two[size_t(4 * 40 + 3)], 0);
    EXPECT_EQ(two[size_t(9 * 40 + 7)], 0);
    EXPECT_EQ(std::count(two.begin(), two.end(), 0), 2);
    // A mask that already excludes the glint: the next brightest goes, nothing outside the mask enters.
    std::vector<uint8_t> mask(r.pixelCount(), 1);
    mask[size_t(4 * 40 + 3)] = 0;
    mask[0] = 0;
    const std::vector<uint8_t> m = withoutBrightestPixels(r, mask, 0.001);
    EXPECT_EQ(m[0], 0);
    EXPECT_EQ(m[size_t(9 * 40 + 7)], 0);
    EXPECT_EQ(std::count(m.begin(), m.end(), 0), 3);
    // A test image wrong only at the glint: large relRMSE, zero once the glint is left out.
    EnvMap t = r;
    t.pixel(3, 4)[1] = 10.0f;
    EXPECT_GT(compareImages(r, t).relRmse, 0.5);
    EXPECT_EQ(compareImages(r, t, all).relRmse, 0.0);
    EXPECT_EQ(withoutBrightestPixels(r, {}, 0.0), std::vector<uint8_t>(r.pixelCount(), 1));
    EXPECT_THROW(withoutBrightestPixels(r, {}, 1.0), std::logic_error);
    EXPECT_THROW(withoutBrightestPixels(r, {1, 0}, 0.001), std::logic_error);
}

TEST(ImageCompare, pixelsTheTestLeavesUncoveredAreCountedAndLeftOutOfTheComparison) {
    EnvMap r = testutil::constantMap(20, 10, 1.0f);
    std::vector<uint8_t> mask(r.pixelCount(), 1);
    mask[5] = 0;  // background in the reference
    std::vector<float> alpha(r.pixelCount(), 1.0f);
    alpha[17] = 0.0f;  // a coverage tie: the reference's floor, the test's background
    alpha[5] = 0.0f;   // background in both: not counted
    EnvMap t = r;
    t.pixel(17, 0)[0] = t.pixel(17, 0)[1] = t.pixel(17, 0)[2] = 0.0f;
    int64_t off = -1;
    const std::vector<uint8_t> both = withTestCoverage(mask, alpha, &off);
    EXPECT_EQ(off, 1);
    EXPECT_EQ(both[17], 0);
    EXPECT_EQ(both[5], 0);
    EXPECT_EQ(std::count(both.begin(), both.end(), 1), int64_t(r.pixelCount()) - 2);
    EXPECT_GT(compareImages(r, t, mask).relRmse, 0.05);  // one pixel of 199 decides
    EXPECT_EQ(compareImages(r, t, both).relRmse, 0.0);
    EXPECT_THROW(withTestCoverage(mask, {1.0f}), std::logic_error);
}

}  // namespace
}  // namespace envlight

// The error map's colour is the error's share of the mean reference luminance: red where TEST is
// brighter, blue where darker, saturating at the scale, black where equal, grey off the mask.
TEST(ImageCompare, errorMapColoursTheSignedErrorAsAShareOfTheMeanLuminance) {
    envlight::EnvMap ref = envlight::testutil::constantMap(4, 1, 1.0f), test = ref;
    for (int c = 0; c < 3; ++c) {
        test.pixel(1, 0)[c] = 1.05f;  // +5 % of the mean: half of scale 0.1
        test.pixel(2, 0)[c] = 0.5f;   // -50 %: saturated blue
    }
    const std::vector<uint8_t> mask{1, 1, 1, 0};
    const envlight::Rgb8Image m = envlight::errorMap(ref, test, mask, 0.1);
    ASSERT_EQ(m.width, 4);
    auto px = [&](int x, int c) { return int(m.pixels[3 * size_t(x) + c]); };
    EXPECT_EQ(px(0, 0) + px(0, 1) + px(0, 2), 0);
    EXPECT_NEAR(px(1, 0), 128, 1);
    EXPECT_EQ(px(1, 2), 0);
    EXPECT_EQ(px(2, 2), 255);
    EXPECT_EQ(px(2, 0), 0);
    EXPECT_EQ(px(3, 0), px(3, 2));
    EXPECT_GT(px(3, 0), 0);
    EXPECT_THROW(envlight::errorMap(ref, test, {0, 0, 0, 0}, 0.1), std::logic_error);
}
