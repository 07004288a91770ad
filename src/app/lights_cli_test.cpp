// `envlight lights` as a user runs it: every format on the real maps, batches, bad counts.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/cli_test_util.h"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace {
namespace fs = std::filesystem;

using Result = envlight::testing::CliRun;

Result run(const std::string& args, bool mergeStderr = true) { return envlight::testing::runCli(args, "", mergeStderr); }

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

fs::path freshDir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("envlight_lights_cli_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

const std::string kData = ENVLIGHT_TEST_DATA;

TEST(LightsCli, jsonToStdoutParsesAndCarriesTheRequestedCount) {
    const Result r = run("lights " + kData + "/studio.exr --count 8 --method median -o -", false);
    ASSERT_EQ(r.code, 0);
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["lights"].size(), 8u);
    EXPECT_EQ(j["method"], "median");
}

// --refit none gives the papers' lights exactly: the same regions and directions as the refit's,
// with the unscaled intensities; the refit changes intensities only, says so in the JSON, and
// --report prints the energy change and the error before and after (lower after).
TEST(LightsCli, refitNoneIsThePapersLightsAndTheReportShowsBothErrors) {
    const Result none = run("--cpu lights " + kData + "/city.exr -n 64 --refit none -o -", false);
    const Result fit = run("--cpu lights " + kData + "/city.exr -n 64 --refit irradiance -o -", false);
    ASSERT_EQ(none.code, 0);
    ASSERT_EQ(fit.code, 0);
    const auto a = nlohmann::json::parse(none.out), b = nlohmann::json::parse(fit.out);
    EXPECT_EQ(a["refit"], "none");
    EXPECT_EQ(b["refit"], "irradiance");
    ASSERT_EQ(a["lights"].size(), 64u);
    ASSERT_EQ(b["lights"].size(), 64u);
    int scaled = 0;
    for (size_t i = 0; i < 64; ++i) {
        EXPECT_EQ(a["lights"][i]["direction"], b["lights"][i]["direction"]);
        EXPECT_EQ(a["lights"][i]["region"], b["lights"][i]["region"]);
        const double ra = a["lights"][i]["rgb"][0], rb = b["lights"][i]["rgb"][0];
        const double ga = a["lights"][i]["rgb"][1], gb = b["lights"][i]["rgb"][1];
        if (ra > 0) {
            EXPECT_NEAR(gb / rb, ga / ra, 1e-12 * (ga / ra)) << "colour kept";
        }
        scaled += ra != rb;
    }
    EXPECT_GT(scaled, 32);
    const Result rep = run("--cpu lights " + kData + "/city.exr -n 64 --report -o -");
    ASSERT_EQ(rep.code, 0);
    EXPECT_NE(rep.out.find("refit irradiance: energy "), std::string::npos) << rep.out;
    auto relRmsAfter = [&](const std::string& tag) {
        const size_t at = rep.out.find(tag);
        EXPECT_NE(at, std::string::npos) << rep.out;
        return std::stod(rep.out.substr(rep.out.find("rel-RMS ", at) + 8));
    };
    EXPECT_LT(relRmsAfter("after the refit:"), relRmsAfter("before the refit:"));
}

// --format usda read back by OpenUSD itself (usd-core in build/usd-venv, tools/install-deps.sh):
// the stage opens and each DistantLight's world direction, colour x intensity and angle agree
// with the JSON export of the same set (tools/check_usd.py), at a non-default lux per unit.
TEST(LightsCli, usdaExportIsReadBackByOpenUsdAndMatchesTheJson) {
    const fs::path d = freshDir("usda");
    ASSERT_TRUE(fs::exists(ENVLIGHT_USD_PYTHON)) << "run tools/install-deps.sh (it installs usd-core)";
    for (const char* map : {"studio.exr", "city.exr"}) {
        const std::string base = "--cpu lights " + kData + "/" + map + " -n 32 --lux-per-unit 683 ";
        ASSERT_EQ(run(base + "--format json -o " + (d / "l.json").string()).code, 0);
        ASSERT_EQ(run(base + "--format usda -o " + (d / "l.usda").string()).code, 0);
        const std::string cmd = std::string(ENVLIGHT_USD_PYTHON) + " " + ENVLIGHT_CHECK_USD + " " + (d / "l.usda").string() +
                                " " + (d / "l.json").string() + " 683 2>&1";
        FILE* p = popen(cmd.c_str(), "r");
        ASSERT_NE(p, nullptr);
        std::string out;
        char buf[512];
        while (fgets(buf, sizeof buf, p)) out += buf;
        const int status = pclose(p);
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
        EXPECT_NE(out.find("OpenUSD read 32 DistantLights"), std::string::npos) << out;
    }
}

TEST(LightsCli, everyFormatParsesBack) {
    const fs::path d = freshDir("formats");
    for (const char* format : {"json", "gltf", "pbrt", "mitsuba"}) {
        const fs::path out = d / (std::string("studio.") + format);
        // --cpu: the formats do not depend on the path; the GPU path has its own tests.
        const Result r = run("--cpu lights " + kData + "/studio.exr --count 16 --split dfs --format " + format + " -o " +
                             out.string());
        ASSERT_EQ(r.code, 0) << r.out;
        const std::string text = slurp(out);
        if (std::string(format) == "json") {
            const auto j = nlohmann::json::parse(text);
            EXPECT_EQ(j["lights"].size(), j["count_produced"].get<size_t>());
        } else if (std::string(format) == "gltf") {
            const auto j = nlohmann::json::parse(text);
            EXPECT_EQ(j["asset"]["version"], "2.0");
            EXPECT_EQ(j["extensions"]["KHR_lights_punctual"]["lights"].size(), 16u);
        } else if (std::string(format) == "pbrt") {
            size_t n = 0;
            for (size_t p = text.find("LightSource \"distant\""); p != std::string::npos; p = text.find("LightSource \"distant\"", p + 1)) ++n;
            EXPECT_EQ(n, 16u);
        } else {
            size_t n = 0;
            for (size_t p = text.find("type=\"directional\""); p != std::string::npos; p = text.find("type=\"directional\"", p + 1)) ++n;
            EXPECT_EQ(n, 16u);
        }
    }
}

TEST(LightsCli, aBatchOverTheRealMapsCutsOnTheGpuAndWritesEveryMapsLightsForBothMethods) {
    for (const char* method : {"median", "variance"}) {
        const fs::path d = freshDir(std::string("maps_") + method);
        const Result r =
            run("--gpu lights " + kData + " --count 16 --split dfs --method " + method + " --out-dir " + d.string());
        ASSERT_EQ(r.code, 0) << r.out;
        EXPECT_NE(r.out.find("cuts GPU"), std::string::npos) << r.out;
        for (const char* map : {"city", "forest", "interior", "studio"}) {
            const auto j = nlohmann::json::parse(slurp(d / (std::string(map) + ".json")));
            EXPECT_EQ(j["method"], method);
            EXPECT_GE(j["lights"].size(), 8u) << map;
        }
    }
}

TEST(LightsCli, batchOverAFolderWritesOneOutputPerMapNamedAfterIt) {
    const fs::path d = freshDir("batch");
    const Result r = run("lights " + kData + " --count 4 --out-dir " + d.string() + " --previews --report --normals 256");
    ASSERT_EQ(r.code, 0) << r.out;
    for (const char* map : {"city", "forest", "interior", "studio"}) {
        EXPECT_TRUE(fs::exists(d / (std::string(map) + ".json"))) << map;
        EXPECT_TRUE(fs::exists(d / (std::string(map) + ".preview.png"))) << map;
    }
    EXPECT_NE(r.out.find("irradiance rel-RMS"), std::string::npos) << r.out;
}

TEST(LightsCli, badCountsAreUsageErrors) {
    for (const char* c : {"0", "-3", "abc", "2.5"}) {
        const Result r = run("lights builtin:sky:64x32 --count " + std::string(c));
        EXPECT_EQ(r.code, 2) << c << ": " << r.out;
    }
    const Result dfs = run("lights builtin:sky:64x32 --split dfs --count 6");
    EXPECT_EQ(dfs.code, 2) << dfs.out;
    EXPECT_NE(dfs.out.find("power of two"), std::string::npos) << dfs.out;
}

TEST(LightsCli, moreLightsThanPixelsIsClampedWithAWarning) {
    const fs::path d = freshDir("clamped");
    const Result r = run("lights builtin:sky:8x4 --count 100 -o " + (d / "l.json").string());
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("at most 32"), std::string::npos) << r.out;
}

TEST(LightsCli, unwritableOutputFailsWithoutPartialFile) {
    const fs::path d = freshDir("unwritable");
    const fs::path out = d / "missing_dir" / "lights.json";
    const Result r = run("lights builtin:sky:64x32 -o " + out.string());
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_TRUE(fs::is_empty(d));
}

TEST(LightsCli, badMapInABatchDoesNotStopTheOthers) {
    const fs::path d = freshDir("badbatch");
    std::ofstream(d / "broken.exr") << "garbage";
    const fs::path outDir = d / "out";
    const Result r = run("lights " + (d / "broken.exr").string() + " " + kData + "/studio.exr --count 4 --out-dir " +
                         outDir.string());
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_TRUE(fs::exists(outDir / "studio.json"));
    EXPECT_FALSE(fs::exists(outDir / "broken.json"));
}

}  // namespace
