// `envlight compare` and `envlight reference` as a user runs them: exit codes (compare: 0
// within, 1 beyond, 2 error), one-line errors, no partial outputs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "app/cli_test_util.h"
#include "core/image/image_compare.h"
#include "core/lights/light_test_util.h"

namespace {

namespace fs = std::filesystem;

using envlight::testing::CliRun;

CliRun run(const std::string& args) { return envlight::testing::runCli(args); }
int lines(const std::string& s) { return envlight::testing::lineCount(s); }

fs::path testDir() {
    const fs::path d = fs::temp_directory_path() / "envlight_reference_cli_test";
    fs::create_directories(d);
    return d;
}

std::string writeImage(const std::string& name, float value, int w = 8, int h = 4, bool alpha = true) {
    envlight::EnvMap m = envlight::testutil::constantMap(w, h, value);
    std::vector<float> a;
    if (alpha) {
        a.assign(m.pixelCount(), 0.0f);
        a[0] = 1.0f;
    }
    const std::string p = (testDir() / name).string();
    envlight::writeExr(p, m, a);
    return p;
}

TEST(CompareCli, exitCodesAreZeroWithinOneBeyondTwoOnError) {
    const std::string a = writeImage("a.exr", 1.0f), b = writeImage("b.exr", 1.02f);
    // relRMSE = bias = 0.02 exactly (uniform scale); PSNR = 10 log10(1 / 0.02^2) = 33.98 dB.
    CliRun r = run("compare " + a + " " + b);
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("relrmse 0.02"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("psnr 33.97"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("bias 0.02"), std::string::npos) << r.out;
    EXPECT_EQ(run("compare " + a + " " + b + " --tolerance 0.01").code, 1);
    EXPECT_EQ(run("compare " + a + " " + b + " --metric psnr --tolerance 30").code, 0);
    EXPECT_EQ(run("compare " + a + " " + b + " --metric psnr --tolerance 40").code, 1);
    EXPECT_EQ(run("compare " + a + " " + b + " --metric bias --tolerance 0.019").code, 1);
    // Errors: 2, one line.
    const std::string small = writeImage("small.exr", 1.0f, 4, 4);
    r = run("compare " + a + " " + small);
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find("size mismatch"), std::string::npos) << r.out;
    r = run("compare " + a + " " + (testDir() / "missing.exr").string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
    std::ofstream(testDir() / "garbage.exr") << "not an image";
    EXPECT_EQ(run("compare " + a + " " + (testDir() / "garbage.exr").string()).code, 2);
    EXPECT_EQ(run("compare " + a).code, 2);                       // usage
    EXPECT_EQ(run("compare " + a + " " + b + " --metric x").code, 2);  // usage
}

TEST(CompareCli, geometryMaskComesFromTheReferenceAlpha) {
    // Only pixel 0 has alpha 1; an error elsewhere is invisible with --mask geometry.
    const std::string a = writeImage("ma.exr", 1.0f);
    envlight::EnvMap m = envlight::testutil::constantMap(8, 4, 1.0f);
    m.pixel(5, 2)[1] = 50.0f;
    const std::string b = (testDir() / "mb.exr").string();
    envlight::writeExr(b, m, {});
    EXPECT_EQ(run("compare " + a + " " + b).code, 1);
    const CliRun r = run("compare " + a + " " + b + " --mask geometry");
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("pixels 1\n"), std::string::npos) << r.out;
    // Neither image has alpha: error.
    const std::string c = writeImage("mc.exr", 1.0f, 8, 4, false);
    EXPECT_EQ(run("compare " + c + " " + b + " --mask geometry").code, 2);
}

TEST(ReferenceCli, rendersDeterministicallyAndComparesToItself) {
    const std::string o1 = (testDir() / "r1.exr").string(), o2 = (testDir() / "r2.exr").string();
    const std::string args = "reference builtin:sky:64x32 --size 32x18 --spp 2 -q --seed 7";
    CliRun r = run(args + " -o " + o1);
    ASSERT_EQ(r.code, 0) << r.out;
    ASSERT_EQ(run(args + " --threads 1 -o " + o2).code, 0);
    r = run("compare " + o1 + " " + o2 + " --mask geometry --tolerance 0");
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("relrmse 0\n"), std::string::npos) << r.out;
    const envlight::RgbaImage img = envlight::readExrRgba(o1);
    EXPECT_EQ(img.rgb.width, 32);
    ASSERT_EQ(img.alpha.size(), size_t(32 * 18));
}

TEST(ReferenceCli, badInputsFailWithOneLineAndNoOutputFile) {
    const fs::path out = testDir() / "never.exr";
    fs::remove(out);
    CliRun r = run("reference " + (testDir() / "missing.exr").string() + " --size 8x8 --spp 1 -o " + out.string());
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
    r = run("reference builtin:sky:16x8 --scene " + (testDir() / "missing.obj").string() + " --size 8x8 -o " +
            out.string());
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
    r = run("reference builtin:sky:16x8 --size 8x8 -o " + (testDir() / "no_such_dir" / "x.exr").string());
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
    EXPECT_EQ(run("reference builtin:sky:16x8 --size 8x8 --spp 0 -o " + out.string()).code, 2);
    EXPECT_EQ(run("reference builtin:sky:16x8 --size 8by8 -o " + out.string()).code, 2);
    EXPECT_EQ(run("reference builtin:sky:16x8 --size 8x8 --eye 0,0 -o " + out.string()).code, 2);
    EXPECT_FALSE(fs::exists(out));
}

}  // namespace

namespace {

TEST(BenchRenderCli, writesTablesCsvAndContactSheetForATinyRun) {
    const fs::path dir = testDir() / "bench";
    fs::remove_all(dir);
    const CliRun r = run("bench render --map builtin:sky:64x32 --scenes builtin:default --counts 2,4 --size 32x18 "
                         "--ref-spp 8 --repeat 1 --max-spp 16 --out-dir " + dir.string());
    ASSERT_EQ(r.code, 0) << r.out;
    for (const char* f : {"bench_render.md", "bench_render.csv", "contact_default.png", "reference_default.exr"})
        EXPECT_TRUE(fs::exists(dir / f)) << f;
    std::ifstream csv(dir / "bench_render.csv");
    std::string header;
    std::getline(csv, header);
    EXPECT_NE(header.find("relrmse_trimmed"), std::string::npos) << header;
    EXPECT_NE(header.find(",speedup,"), std::string::npos) << header;
    EXPECT_NE(header.find(",speedup_trimmed"), std::string::npos) << header;
    int rows = 0, rasterRowsWithSpeedups = 0, splitSumRows = 0, lightsRows = 0, tracedRows = 0, splitRows = 0;
    for (std::string line; std::getline(csv, line);) {
        ++rows;
        // Light-set rows carry the specular they used, a positive speedup for both metrics and
        // (raster) the count of uncovered pixels; raster rows also their split error.
        if (line.find("Monte Carlo") != std::string::npos) continue;
        std::vector<std::string> cells;
        std::stringstream ss(line);
        for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
        while (cells.size() < 24) cells.push_back("");  // getline drops a trailing empty cell
        ASSERT_EQ(cells.size(), 24u) << line;
        EXPECT_GE(std::stoll(cells[20]), 0) << line;
        EXPECT_LT(std::stoll(cells[20]), 32 * 18 / 100) << line;  // ties: a handful at most
        if (std::stod(cells[16]) > 0 && std::stod(cells[19]) > 0) ++rasterRowsWithSpeedups;
        if (cells[21] == "ray-traced") {
            ++tracedRows;
            continue;
        }
        EXPECT_EQ(cells[21], "raster") << line;
        splitSumRows += cells[2] == "split-sum";
        lightsRows += cells[2] == "lights";
        // The two parts of the error: the light set's and the shadow maps'.
        if (std::stod(cells[22]) > 0 && std::stod(cells[23]) > 0) ++splitRows;
    }
    EXPECT_EQ(rows, 7 * 2);  // (median, variance) x (split-sum, lights specular, ray-traced), Monte Carlo; x 2 counts
    EXPECT_EQ(rasterRowsWithSpeedups, 6 * 2);
    EXPECT_EQ(splitSumRows, 4);
    EXPECT_EQ(lightsRows, 4);
    EXPECT_EQ(tracedRows, 4);
    EXPECT_EQ(splitRows, 8);
    EXPECT_NE(r.out.find("| variance | split-sum | 4 |"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("| variance | lights | 4 |"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("The report's rows"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("| variance | 4 |"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("speedup trimmed"), std::string::npos) << r.out;

    // One specular only: its rows alone.
    const CliRun one = run("bench render --map builtin:sky:64x32 --scenes builtin:default --counts 2 --size 32x18 "
                           "--ref-spp 8 --repeat 1 --no-search --specular lights --out-dir " + dir.string());
    ASSERT_EQ(one.code, 0) << one.out;
    EXPECT_NE(one.out.find("| variance | lights | 2 |"), std::string::npos) << one.out;
    EXPECT_EQ(one.out.find("split-sum |"), std::string::npos) << one.out;
    EXPECT_EQ(run("bench render --specular mirror --out-dir " + dir.string()).code, 2);
}

}  // namespace

namespace {

// `reference --lights N` and --pixel-filter, in a folder of their own (removed at the end).
struct LightsDir {
    const fs::path dir = fs::temp_directory_path() / "envlight_reference_lights_cli_test";
    LightsDir() {
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    ~LightsDir() { fs::remove_all(dir); }
    std::string path(const char* name) const { return (dir / name).string(); }
};

TEST(ReferenceCli, lightsRayTracesTheLightSetToAValidExrAndNamesWhatItRendered) {
    const LightsDir d;
    const std::string base = "reference builtin:sky:64x32 --size 32x18 -q --lights 8 ";
    CliRun r = run(base + "-o " + d.path("point.exr"));
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("8 lights (variance, greedy, refit irradiance) ray-traced, point, box filter x 4"), std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("M shadow rays ("), std::string::npos) << r.out;
    const envlight::RgbaImage img = envlight::readExrRgba(d.path("point.exr"));
    EXPECT_EQ(img.rgb.width, 32);
    EXPECT_EQ(img.rgb.height, 18);
    ASSERT_EQ(img.alpha.size(), size_t(32 * 18));
    r = run(base + "--method median --refit none --light-shape region --shadow-samples 4 --pixel-filter box --pixel-samples 4 -o " +
            d.path("region.exr"));
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("8 lights (median, greedy, refit none) ray-traced, region x 4 shadow rays, box filter x 4"),
              std::string::npos)
        << r.out;
    r = run(base + "--light-shape disc -o " + d.path("disc.exr"));
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("disc x 16 shadow rays"), std::string::npos) << r.out;
}

// Box: edge pixels are partly covered, so some alpha lies strictly between 0 and 1.
TEST(ReferenceCli, boxPixelFilterAveragesEdgePixelsForMonteCarloAndLights) {
    const LightsDir d;
    for (const std::string mode : {"--spp 2", "--lights 4 --pixel-samples 4"}) {
        const std::string out = d.path("box.exr");
        const CliRun r = run("reference builtin:sky:64x32 --size 32x18 -q --pixel-filter box " + mode + " -o " + out);
        ASSERT_EQ(r.code, 0) << r.out;
        EXPECT_NE(r.out.find("box filter"), std::string::npos) << r.out;
        const envlight::RgbaImage img = envlight::readExrRgba(out);
        int partial = 0;
        for (float a : img.alpha) partial += a > 0.0f && a < 1.0f;
        EXPECT_GT(partial, 0) << mode;
    }
}

TEST(ReferenceCli, lightsRefusesMonteCarloOptionsAndLightOptionsNeedLightsWithOneLineUsageErrors) {
    const LightsDir d;
    const std::string out = d.path("never.exr");
    const std::string base = "reference builtin:sky:16x8 --size 8x8 -q ";
    for (const std::string bad : {"--lights 4 --spp 2", "--lights 4 --estimator light", "--lights 4 --sampler independent",
                                  "--light-shape disc", "--shadow-samples 4", "--pixel-samples 4", "--method median",
                                  "--lights 4 --light-shape sphere", "--pixel-filter gauss", "--lights 3 --split dfs",
                                  "--lights 4 --shadow-samples 0"}) {
        const CliRun r = run(base + bad + " -o " + out);
        EXPECT_EQ(r.code, 2) << bad << ": " << r.out;
        EXPECT_EQ(lines(r.out), 1) << bad << ": " << r.out;
    }
    const CliRun r = run(base + "--lights 3 --split dfs -o " + out);
    EXPECT_NE(r.out.find("--lights"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out));
}

}  // namespace
