// `envlight bench lights` as a user runs it: a row per path, method and count, and the GPU cut
// search held against its CPU reference on the same map.
#include <gtest/gtest.h>

#include <string>

#include "app/cli_test_util.h"

namespace {

TEST(BenchLightsCli, reportsEveryPathMethodAndCountWithTheCpuLeavesTheGpuAlsoMade) {
    const auto [r, j] = envlight::testing::runBenchJson("--gpu bench lights --sizes 64x32 --counts 4,16 --repeat 1",
                                                        "envlight_bench_lights_cli_test");
    ASSERT_EQ(r.code, 0) << r.out;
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
}

}  // namespace
