// PNG tone mapping (core/image/filmic.h): the ACES fit's shape, sRGB, exposure.
#include <gtest/gtest.h>

#include <cmath>

#include "core/image/filmic.h"

namespace envlight {
namespace {

TEST(Filmic, acesIsMonotonicFromBlackToWhiteAndSrgbMatchesTheStandard) {
    EXPECT_EQ(acesFilmic(0), 0);
    EXPECT_EQ(acesFilmic(-1), 0);
    EXPECT_EQ(acesFilmic(NAN), 0);
    EXPECT_EQ(acesFilmic(1e6), 1);
    double prev = 0;
    for (double x = 1e-4; x < 100; x *= 1.1) {
        const double y = acesFilmic(x);
        EXPECT_GE(y, prev);
        prev = y;
    }
    EXPECT_NEAR(acesFilmic(0.18), 0.18 * (2.51 * 0.18 + 0.03) / (0.18 * (2.43 * 0.18 + 0.59) + 0.14), 1e-15);
    EXPECT_NEAR(srgbEncode(0.0031308), 0.04045, 1e-5);
    EXPECT_NEAR(srgbEncode(1.0), 1.0, 1e-12);
    EXPECT_NEAR(srgbEncode(0.5), 0.735357, 1e-6);
}

TEST(Filmic, autoExposureMapsTheLogAverageOfTheMaskedPixelsToMiddleGrey) {
    EnvMap m;
    m.width = 2, m.height = 1;
    m.rgb = {4, 4, 4, 1000, 1000, 1000};
    EXPECT_NEAR(autoExposureEv(m, {1.0f, 0.0f}), std::log2(0.18 / 4), 1e-9);  // the masked pixel only
    EXPECT_NEAR(autoExposureEv(m), std::log2(0.18) - 0.5 * (std::log2(4.0) + std::log2(1000.0)), 1e-9);
    EnvMap black = m;
    black.rgb.assign(6, 0.0f);
    EXPECT_EQ(autoExposureEv(black), 0.0);
    const Rgb8Image img = toneMapFilmic(m, std::log2(0.18 / 4));
    EXPECT_EQ(img.at(0, 0)[0], uint8_t(std::lround(255 * srgbEncode(acesFilmic(0.18)))));
    EXPECT_EQ(img.at(1, 0)[1], 255);
}

}  // namespace
}  // namespace envlight
