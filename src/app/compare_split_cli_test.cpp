// `envlight compare REF TEST TRACED`: TEST's error split into the light set's (TRACED against
// REF) and the shadow maps' (TEST against TRACED), on uniform images where every metric is known
// in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "app/cli_test_util.h"
#include "core/io/envmap_io.h"
#include "core/lights/light_test_util.h"

namespace {

namespace fs = std::filesystem;

using envlight::testing::CliRun;

fs::path testDir() {
    const fs::path d = fs::temp_directory_path() / "envlight_compare_split_cli_test";
    fs::create_directories(d);
    return d;
}

std::string writeUniform(const std::string& name, float value, int w = 8, int h = 4) {
    const std::string p = (testDir() / name).string();
    envlight::writeExr(p, envlight::testutil::constantMap(w, h, value), std::vector<float>(size_t(w) * h, 1.0f));
    return p;
}

double valueOf(const std::string& out, const std::string& key) {
    const size_t at = out.find("\n" + key + " ");
    if (at == std::string::npos) return NAN;
    return std::stod(out.substr(at + key.size() + 2));
}

TEST(CompareSplitCli, partsAreEachPairsMetricsAndBoundTheWhole) {
    // REF 1, TRACED 1.1 (light set +10 %), TEST 1.21 (shadows +10 % over TRACED): relRMSE is the
    // relative offset of uniform images, so lightset 0.1, shadow 0.1, whole 0.21 = 0.1 + 0.1 x 1.1.
    const std::string r = writeUniform("ref.exr", 1.0f), s = writeUniform("traced.exr", 1.1f), t = writeUniform("test.exr", 1.21f);
    const CliRun c = envlight::testing::runCli("compare " + r + " " + t + " " + s + " --tolerance 0.25");
    ASSERT_EQ(c.code, 0) << c.out;
    const std::string out = "\n" + c.out;
    EXPECT_NEAR(valueOf(out, "relrmse"), 0.21, 1e-6) << c.out;
    EXPECT_NEAR(valueOf(out, "lightset_relrmse"), 0.1, 1e-6) << c.out;
    EXPECT_NEAR(valueOf(out, "shadow_relrmse"), 0.1, 1e-6) << c.out;
    EXPECT_NEAR(valueOf(out, "lightset_bias"), 0.1, 1e-6) << c.out;
    EXPECT_NEAR(valueOf(out, "shadow_bias"), 0.1, 1e-6) << c.out;
    EXPECT_NEAR(valueOf(out, "traced_over_ref_norm"), 1.1, 1e-6) << c.out;
    // The bound of cmd_compare.cpp's header holds, here with equality (all errors aligned).
    EXPECT_LE(valueOf(out, "relrmse"),
              valueOf(out, "lightset_relrmse") + valueOf(out, "shadow_relrmse") * valueOf(out, "traced_over_ref_norm") + 1e-9);
    // The verdict is still TEST against REF.
    EXPECT_EQ(envlight::testing::runCli("compare " + r + " " + t + " " + s + " --tolerance 0.2").code, 1);
    // Without TRACED, no split lines.
    const CliRun two = envlight::testing::runCli("compare " + r + " " + t + " --tolerance 0.25");
    EXPECT_EQ(two.out.find("lightset_"), std::string::npos) << two.out;
}

TEST(CompareSplitCli, aTracedImageOfAnotherSizeIsOneLineExitTwoAndNothingPrinted) {
    const std::string r = writeUniform("ref2.exr", 1.0f), t = writeUniform("test2.exr", 1.0f);
    const std::string s = writeUniform("small.exr", 1.0f, 4, 4);
    const CliRun c = envlight::testing::runCli("compare " + r + " " + t + " " + s);
    EXPECT_EQ(c.code, 2) << c.out;
    EXPECT_EQ(envlight::testing::lineCount(c.out), 1) << c.out;
    EXPECT_NE(c.out.find("size mismatch"), std::string::npos) << c.out;
    const CliRun missing = envlight::testing::runCli("compare " + r + " " + t + " " + (testDir() / "none.exr").string());
    EXPECT_EQ(missing.code, 2) << missing.out;
    EXPECT_EQ(envlight::testing::lineCount(missing.out), 1) << missing.out;
}

}  // namespace
