// `envlight bench sat` as a user runs it: the table and the JSON carry the kernel time, the
// copy-shader floor measured beside it, their ratio and the machine's load.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "app/cli_test_util.h"

namespace {

namespace fs = std::filesystem;

TEST(BenchSatCli, reportsKernelCopyFloorRatioLoadPassTimesAndPrecisionPerSize) {
    const auto [r, j] = envlight::testing::runBenchJson("bench sat --sizes 64x32,100x37 --repeat 2",
                                                        "envlight_bench_sat_cli_test");
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("kern/cpy"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("passes: chunk sums"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(", band offsets "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("precision: max |GPU - CPU double| box sum = "), std::string::npos) << r.out;
    ASSERT_EQ(j["results"].size(), 2u);
    for (const auto& row : j["results"]) {
        EXPECT_EQ(row["gpu_channel_groups"].get<int>(), 1);
        EXPECT_GE(row["load_average_1min"].get<double>(), 0.0);
        // Both tables keep the derived bound, so they differ by at most twice it.
        EXPECT_GE(row["gpu_error_over_bound"].get<double>(), 0.0);
        EXPECT_LE(row["gpu_error_over_bound"].get<double>(), 2.0);
        const double kern = row["gpu_kernel_ms"], copy = row["copy_shader_ms"];
        if (copy > 0) {  // 0 where the device has no timestamps
            EXPECT_GT(kern, 0.0);
            EXPECT_DOUBLE_EQ(row["ratio_sat_over_copy_shader"].get<double>(), kern / copy);
            // Each pass's minimum over the runs: together no more than the fastest whole run,
            // whose passes they bound one by one (the stamps between passes are contiguous).
            const auto passes = row["gpu_pass_ms"].get<std::vector<double>>();
            ASSERT_EQ(passes.size(), 4u);  // chunk sums, chunk scan, band offsets, write
            double sum = 0;
            for (double ms : passes) {
                EXPECT_GE(ms, 0.0);
                sum += ms;
            }
            EXPECT_GT(sum, 0.0);
            EXPECT_LE(sum, kern * (1 + 1e-9));
        }
    }
}

TEST(BenchSatCli, malformedSizeIsAUsageErrorAndWritesNothing) {
    const fs::path json = fs::temp_directory_path() / "envlight_bench_sat_cli_bad.json";
    fs::remove(json);
    const auto r = envlight::testing::runCli("bench sat --sizes 64by32 --json " + json.string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_EQ(envlight::testing::lineCount(r.out), 1) << r.out;
    EXPECT_FALSE(fs::exists(json));
}

}  // namespace
