// The command line as a user runs it: exit codes, one-line errors, no partial output.
#include <gtest/gtest.h>

#include "app/cli_test_util.h"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>

namespace {

using envlight::testing::CliRun;

CliRun run(const std::string& args, const std::string& env = "") { return envlight::testing::runCli(args, env); }
int lines(const std::string& s) { return envlight::testing::lineCount(s); }

TEST(Cli, mainJobRunsOnBuiltinSkyAndChecksGpuAgainstCpu) {
    const CliRun r = run("info builtin:sky:256x128");
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("GPU vs CPU totals"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("validation"), std::string::npos) << r.out;
}

TEST(Cli, missingVulkanLoaderGivesOneLineAndExitCode3) {
    const CliRun r = run("info builtin:sky:64x32", "ENVLIGHT_VULKAN_LOADER=/nonexistent/libvulkan.so.1");
    EXPECT_EQ(r.code, 3) << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find("no Vulkan loader"), std::string::npos) << r.out;
}

TEST(Cli, missingDriverGivesExitCode3) {
    // A loader that finds no ICD at all.
    const CliRun r = run("info builtin:sky:64x32", "VK_ICD_FILENAMES=/nonexistent.json VK_DRIVER_FILES=/nonexistent.json");
    EXPECT_EQ(r.code, 3) << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
}

TEST(Cli, nonexistentDeviceIndexGivesExitCode3) {
    const CliRun r = run("--device 99 info builtin:sky:64x32");
    EXPECT_EQ(r.code, 3) << r.out;
    EXPECT_NE(r.out.find("does not exist"), std::string::npos) << r.out;
}

TEST(Cli, badMapFileGivesOneLineAndExitCode1) {
    const auto dir = std::filesystem::temp_directory_path() / "envlight_cli_test";
    std::filesystem::create_directories(dir);
    const auto bad = dir / "garbage.exr";
    std::ofstream(bad) << "this is not an image";
    const CliRun r = run("info " + bad.string());
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find("garbage.exr"), std::string::npos) << r.out;
    const CliRun missing = run("info " + (dir / "missing.exr").string());
    EXPECT_EQ(missing.code, 1) << missing.out;
}

TEST(Cli, usageErrorsGiveExitCode2) {
    EXPECT_EQ(run("info").code, 2);
    EXPECT_EQ(run("--weighting bogus info builtin:sky:8x4").code, 2);
    EXPECT_EQ(run("info builtin:sky:0x4").code, 1);
    EXPECT_EQ(run("nosuchcommand").code, 2);
}

TEST(Cli, cpuFlagBuildsWithoutGpu) {
    const CliRun r = run("--cpu info builtin:sky:64x32", "ENVLIGHT_VULKAN_LOADER=/nonexistent/libvulkan.so.1");
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("CPU"), std::string::npos) << r.out;
}

}  // namespace
