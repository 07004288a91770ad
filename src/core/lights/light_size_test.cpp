// The angular size of a light (core/lights/light_size.h).
#include "core/lights/light_size.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/frame.h"

namespace envlight {
namespace {

TEST(LightSize, angularRadiusOfADiskAndOfTheEnergyInsideARegion) {
    Light l;
    l.solidAngle = kTwoPi * (1 - std::cos(0.2));
    EXPECT_NEAR(regionAngularRadius(l), 0.2, 1e-12);
    l.solidAngle = 4 * kPi;
    EXPECT_NEAR(regionAngularRadius(l), kPi, 1e-12);
    // A region holding one bright pixel: its energy spreads over about that pixel only.
    EnvMap m;
    m.width = 64, m.height = 32;
    m.rgb.assign(size_t(64 * 32 * 3), 0.0f);
    float* p = m.pixel(10, 12);
    p[0] = p[1] = p[2] = 100.0f;
    Light big;
    big.region = {0, 0, 32, 32};
    big.direction = directionFromThetaPhi(pixelTheta(12, 32), pixelPhi(10, 64));
    big.solidAngle = kTwoPi;  // half the sphere
    const std::vector<double> r = energyAngularRadii(m, {big});
    EXPECT_LT(r[0], 1e-9);  // all energy at the light's own direction
    EXPECT_NEAR(regionAngularRadius(big), kPi / 2, 1e-12);
}

}  // namespace
}  // namespace envlight
