// `envlight bench lights` as a user runs it: a row per path, method and count, and the GPU cut
// search held against its CPU reference on the same map.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "app/cli_test_util.h"

namespace {
namespace fs = std::filesystem;

TEST(BenchLightsCli, reportsEveryPathMethodAndCountWithTheCpuLeavesTheGpuAlsoMade) {
    const fs::path dir = fs::temp_directory_path() / "envlight_bench_lights_cli_test";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path json = dir / "bench_lights.json";
    const auto r = envlight::testing::runCli("--gpu bench lights --sizes 64x32 --counts 4,16 --repeat 1 --json " +
                                             json.string());
    ASSERT_EQ(r.code, 0) << r.out;
    std::ifstream in(json);
    const nlohmann::json j = nlohmann::json::parse(in);
    ASSERT_EQ(j["results"].size(), 8u) << r.out;  // {gpu, cpu} x {median, variance} x {4, 16}
    int compared = 0;
    for (const auto& row : j["results"]) {
        const int produced = row["produced"].get<int>();
        EXPECT_EQ(produced, row["count"].get<int>());
        if (row["path"] == "cpu" && !row["leaves_same_as_gpu"].is_null()) {
            const int same = row["leaves_same_as_gpu"].get<int>();
            EXPECT_GE(same, 0);
            EXPECT_LE(same, produced);
            ++compared;
        }
        if (row["path"] == "gpu") {
            EXPECT_TRUE(row["leaves_same_as_gpu"].is_null());
        }
    }
    // Where the GPU searched the cuts, every CPU row is compared with it, and says so.
    if (j["results"][0]["cuts_on"] == "GPU") {
        EXPECT_EQ(compared, 4) << r.out;
        EXPECT_NE(r.out.find("leaves as the GPU's: "), std::string::npos) << r.out;
    }
    fs::remove_all(dir);
}

}  // namespace
