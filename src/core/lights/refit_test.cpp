#include "core/lights/refit.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/io/envmap_io.h"
#include "core/lights/light_test_util.h"

namespace envlight {
namespace {

std::vector<Light> varianceLights(const SummedAreaTable& sat, int n) {
    PartitionOptions po;
    po.method = Method::Variance;
    po.split = Split::Greedy;
    po.count = n;
    return computeLights(sat, partitionMap(sat, po).leaves);
}

// Lights that are the map exactly (one per lit pixel, at its centre) but with wrong
// intensities: the fit's residual is zero only at the true ones, so without the ridge the
// refit must find them (to the solver's precision), whichever way each was off.
TEST(Refit, recoversWronglyScaledIntensitiesOfLightsThatAreTheMapExactly) {
    EnvMap map = testutil::blackMap(64, 32);
    const int lit[4][2] = {{5, 4}, {20, 12}, {40, 20}, {60, 28}};
    std::vector<Box> regions;
    for (const auto& p : lit) {
        float* px = map.pixel(p[0], p[1]);
        px[0] = 3.0f + float(p[0]) / 10, px[1] = 2.0f, px[2] = 1.0f + float(p[1]) / 10;
        regions.push_back(Box{p[0], p[1], p[0] + 1, p[1] + 1});
    }
    const SummedAreaTable sat = buildSatFast(map);
    const std::vector<Light> truth = computeLights(sat, regions);
    const double wrong[4] = {0.5, 2.0, 1.3, 0.7};
    std::vector<Light> off = truth;
    for (size_t j = 0; j < off.size(); ++j) {
        for (double& c : off[j].rgb) c *= wrong[j];
        off[j].luminance *= wrong[j];
    }
    RefitOptions o;
    o.ridge = 0;
    o.normals = 512;
    RefitStats st;
    const std::vector<Light> fixed = IrradianceRefit(map, o).apply(off, &st);
    ASSERT_EQ(fixed.size(), truth.size());
    for (size_t j = 0; j < truth.size(); ++j) {
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(fixed[j].rgb[c], truth[j].rgb[c], 1e-9 * truth[j].rgb[c]) << j;
        EXPECT_EQ(fixed[j].direction, truth[j].direction);
    }
    EXPECT_LT(st.fitAfter, 1e-9);
    EXPECT_GT(st.fitBefore, 0.1);
    EXPECT_TRUE(st.converged);
}

// On the real test maps at N = 64 and 256 (variance): the judged error (irradiance.h's own
// normals, not the fit's) falls, the total energy moves by well under 1%, no light goes
// negative, and the scales stay near the papers' (the ridge).
TEST(Refit, lowersTheJudgedIrradianceErrorOfRealMapsAndKeepsTheirEnergy) {
    for (const char* name : {"city", "studio"}) {
        const EnvMap map = loadEnvMap(std::string(ENVLIGHT_TEST_DATA) + "/" + name + ".exr").map;
        const SummedAreaTable sat = buildSatFast(map);
        IrradianceOptions io;
        io.normals = 2048;
        const IrradianceReference judge(map, io);
        const IrradianceRefit refit(map);
        for (int n : {64, 256}) {
            const std::vector<Light> lights = varianceLights(sat, n);
            RefitStats st;
            const std::vector<Light> fitted = refit.apply(lights, &st);
            const double before = judge.evaluate(lights).relRms, after = judge.evaluate(fitted).relRms;
            EXPECT_LT(after, 0.8 * before) << name << " N=" << n;
            EXPECT_LT(std::fabs(st.energyChange), 0.01) << name;
            EXPECT_GE(st.minScale, 0.0);
            EXPECT_LT(st.maxScale, 4.0) << name;
            EXPECT_LT(st.fitAfter, st.fitBefore);
        }
    }
}

// A dark light (zero energy) keeps scale 1 and nothing turns NaN; an empty set stays empty.
TEST(Refit, darkLightsAndEmptySetsAreLeftAlone) {
    const EnvMap map = testutil::constantMap(32, 16, 1.0f);
    const SummedAreaTable sat = buildSatFast(map);
    std::vector<Light> lights = varianceLights(sat, 8);
    Light dark = lights[0];
    for (double& c : dark.rgb) c = 0;
    dark.luminance = 0;
    lights.push_back(dark);
    RefitOptions o;
    o.normals = 256;
    const IrradianceRefit refit(map, o);
    RefitStats st;
    const std::vector<Light> out = refit.apply(lights, &st);
    for (const Light& l : out)
        for (double c : l.rgb) EXPECT_TRUE(std::isfinite(c));
    EXPECT_EQ(out.back().rgb[0], 0.0);
    EXPECT_EQ(st.zeroed, 0);
    EXPECT_TRUE(refit.apply({}).empty());
    EXPECT_EQ(parseRefit("irradiance"), Refit::Irradiance);
    EXPECT_EQ(parseRefit("none"), Refit::None);
    EXPECT_FALSE(parseRefit("yes").has_value());
}

}  // namespace
}  // namespace envlight
