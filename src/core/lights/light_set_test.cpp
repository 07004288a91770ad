// The light-set pipeline (core/lights/light_set.h) that every front end calls.
#include "core/lights/light_set.h"

#include <gtest/gtest.h>

#include <cstring>

#include "core/lights/light_size.h"
#include "core/sky.h"

namespace envlight {
namespace {

bool sameLights(const std::vector<Light>& a, const std::vector<Light>& b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (std::memcmp(&a[i], &b[i], sizeof(Light)) != 0) return false;
    return true;
}

// A map and its generator on the CPU tables.
struct Sky {
    explicit Sky(int w, int h) : map(makeDefaultSky(w, h)) {}
    EnvMap map;
    CpuTableBuilder cpu{"test"};
    LightGenerator gen{map, Weighting::Exact, cpu};
};

bool mentions(const std::vector<std::string>& lines, const std::string& what) {
    for (const std::string& l : lines)
        if (l.find(what) != std::string::npos) return true;
    return false;
}

// The pipeline is partitionMap -> computeLights -> refit, nothing else: the same steps by hand
// give the same lights bit for bit, and the refit's input is kept.
TEST(LightSet, generateIsTheCutsThenTheLightsThenTheRefit) {
    Sky s(128, 64);
    LightSetOptions o;
    o.count = 24;
    const LightSet ls = s.gen.generate(o);
    EXPECT_TRUE(ls.warnings.empty());
    ASSERT_TRUE(ls.refitted);
    const SummedAreaTable sat = buildSatFast(s.map, kAllChannels, Weighting::Exact);
    PartitionOptions po;
    po.method = o.method;
    po.split = o.split;
    po.count = 24;
    const Partition p = partitionMap(sat, po);
    const std::vector<Light> papers = computeLights(sat, p.leaves, o.centroid);
    EXPECT_TRUE(sameLights(ls.unrefit, papers));
    RefitOptions ro;
    EXPECT_TRUE(sameLights(ls.lights, IrradianceRefit(s.map, ro).apply(papers)));
    EXPECT_NE(s.gen.satHow().find("(test)"), std::string::npos);
    EXPECT_FALSE(s.gen.gpuCuts());
}

// A greedy set is nested: the first n leaves of one large run, through lightsOf, are the set a
// run of count n gives, refit included (the viewer's slider and Python's at_count rely on it).
TEST(LightSet, lightsOfANestedPrefixEqualGeneratingThatCount) {
    Sky s(128, 64);
    LightSetOptions big;
    big.count = 64;
    const Partition p = s.gen.generate(big).partition;
    for (int n : {1, 7, 32}) {
        LightSetOptions o;
        o.count = n;
        EXPECT_TRUE(sameLights(s.gen.lightsOf(p.leavesAtCount(n), o.centroid, o.refit), s.gen.generate(o).lights)) << n;
    }
}

// Counts beyond the pixels are capped before anything is sized by them, with the line a user
// sees. Not an error, not an allocation of 10^9; and the same lights as the largest count that
// changes anything.
TEST(LightSet, countsBeyondThePixelsAreCappedWithAWarning) {
    Sky s(16, 8);
    for (int64_t count : {int64_t(129), int64_t(1000000000), int64_t(1) << 40}) {
        LightSetOptions o;
        o.count = count;
        const LightSet ls = s.gen.generate(o);
        EXPECT_EQ(ls.lights.size(), 128u);
        EXPECT_TRUE(mentions(ls.warnings, "requested " + std::to_string(count) + " lights, the map yields at most 128"));
        EXPECT_TRUE(sameLights(ls.lights, s.gen.generate(LightSetOptions{.count = 128}).lights));
    }
    // Dfs: any power of two above the pixels recurses until regions are 1 pixel, so 2^40 gives
    // the set 2^20 gives, more than the largest power of two below the 288 pixels.
    Sky odd(24, 12);
    LightSetOptions dfs;
    dfs.split = Split::Dfs;
    dfs.count = int64_t(1) << 40;
    const LightSet d = odd.gen.generate(dfs);
    EXPECT_GT(d.lights.size(), 256u);
    EXPECT_LE(d.lights.size(), 288u);
    EXPECT_TRUE(mentions(d.warnings, "requested 1099511627776 lights, the dfs split yields " +
                                         std::to_string(d.lights.size())));
    LightSetOptions deep = dfs;
    deep.count = int64_t(1) << 20;
    EXPECT_TRUE(sameLights(d.lights, odd.gen.generate(deep).lights));
}

TEST(LightSet, badCountsAreRefusedInOneLine) {
    LightSetOptions o;
    o.count = 0;
    EXPECT_NE(lightSetProblem(o).find("must be >= 1 (got 0)"), std::string::npos);
    o.split = Split::Dfs;
    o.count = 6;
    EXPECT_NE(lightSetProblem(o).find("6 is not a power of two (use 4 or 8"), std::string::npos);
    o.count = 8;
    EXPECT_EQ(lightSetProblem(o), "");
    Sky s(16, 8);
    o.count = 6;
    EXPECT_THROW(s.gen.generate(o), std::invalid_argument);
}

// A black map still tiles into lights (of zero power) but says so (a lit one says nothing: above).
TEST(LightSet, aBlackMapWarnsThatEveryLightHasZeroPower) {
    EnvMap black;
    black.width = 32, black.height = 16;
    black.rgb.assign(black.pixelCount() * 3, 0.0f);
    CpuTableBuilder cpu;
    LightGenerator gen(black, Weighting::Exact, cpu);
    LightSetOptions o;
    o.count = 8;
    const LightSet ls = gen.generate(o);
    ASSERT_EQ(ls.lights.size(), 8u);
    for (const Light& l : ls.lights) EXPECT_EQ(l.rgb[0] + l.rgb[1] + l.rgb[2], 0.0);
    EXPECT_TRUE(mentions(ls.warnings, "the map is black"));
}

// Above kMaxRefitLights the refit's N^2 matrix is not built: the papers' lights, with a warning.
TEST(LightSet, theRefitIsSkippedAboveItsLimitWithAWarning) {
    Sky s(128, 64);  // 8192 pixels
    LightSetOptions o;
    o.count = kMaxRefitLights + 1;
    const LightSet ls = s.gen.generate(o);
    EXPECT_FALSE(ls.refitted);
    EXPECT_TRUE(mentions(ls.warnings, "the refit is skipped above " + std::to_string(kMaxRefitLights) + " lights"));
    o.refit = Refit::None;
    EXPECT_TRUE(sameLights(ls.lights, s.gen.generate(o).lights));
}

TEST(LightSet, angularRadiiAreEachLightsEnergyRadiusWhenAskedFor) {
    Sky s(128, 64);
    LightSetOptions o;
    o.count = 16;
    EXPECT_TRUE(s.gen.generate(o).angularRadii.empty());
    o.angularRadii = true;
    const LightSet ls = s.gen.generate(o);
    EXPECT_EQ(ls.angularRadii, energyAngularRadii(s.map, ls.lights));
}

}  // namespace
}  // namespace envlight
