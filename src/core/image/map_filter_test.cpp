#include "core/image/map_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/frame.h"

namespace envlight {
namespace {

EnvMap randomMap(int w, int h, unsigned seed) {
    EnvMap m;
    m.width = w;
    m.height = h;
    m.rgb.resize(m.pixelCount() * 3);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 4.0f);
    for (float& v : m.rgb) v = u(rng);
    return m;
}

double integral(const EnvMap& m, int c) {
    double s = 0;
    for (int y = 0; y < m.height; ++y)
        for (int x = 0; x < m.width; ++x) s += m.pixel(x, y)[c] * pixelSolidAngleExact(y, m.width, m.height);
    return s;
}

// Each pixel is the mean of its 2x2 block, an odd last row or column repeated.
TEST(MapFilter, halveMapAveragesEachTwoByTwoBlockRepeatingTheOddEdge) {
    const EnvMap m = randomMap(7, 5, 1);
    const EnvMap h = halveMap(m);
    ASSERT_EQ(h.width, 3);
    ASSERT_EQ(h.height, 2);
    for (int y = 0; y < h.height; ++y)
        for (int x = 0; x < h.width; ++x)
            for (int c = 0; c < 3; ++c) {
                const double want = (m.pixel(2 * x, 2 * y)[c] + m.pixel(2 * x + 1, 2 * y)[c] + m.pixel(2 * x, 2 * y + 1)[c] +
                                     m.pixel(2 * x + 1, 2 * y + 1)[c]) /
                                    4;
                EXPECT_NEAR(h.pixel(x, y)[c], want, 1e-6 * want);
            }
    const EnvMap one = halveMap(randomMap(1, 1, 2));
    EXPECT_EQ(one.width, 1);
    EXPECT_EQ(one.height, 1);
}

// Without clipping, a map shrunk by a whole factor keeps sum L dOmega: each output pixel's solid
// angle is the sum of the source pixels' it gathers (float storage: 1e-6 relative per pixel). A
// map already small enough is returned pixel for pixel.
TEST(MapFilter, smoothPartWithoutClippingKeepsTheIntegralAndSmallMapsUnchanged) {
    const EnvMap m = randomMap(512, 256, 3);
    const EnvMap s = smoothPart(m, INFINITY, 128);
    ASSERT_EQ(s.width, 128);
    ASSERT_EQ(s.height, 64);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(integral(s, c), integral(m, c), 1e-5 * integral(m, c));
    const EnvMap same = smoothPart(m, INFINITY, 1024);
    ASSERT_EQ(same.rgb.size(), m.rgb.size());
    for (size_t i = 0; i < m.rgb.size(); ++i) ASSERT_NEAR(same.rgb[i], m.rgb[i], 1e-6f * m.rgb[i]);
    EXPECT_THROW(smoothPart(m, INFINITY, 0), std::invalid_argument);
}

}  // namespace
}  // namespace envlight
