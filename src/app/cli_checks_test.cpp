// Command-line checks found by trying envlight as a careless user (issue "Hardening", part 3):
// each test names the property it checks and runs the built binary in its own folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "app/cli_test_util.h"
#include "core/io/output_test_util.h"

namespace {

namespace fs = std::filesystem;
using namespace envlight::testing;  // runCli, CliRun, lineCount
using envlight::outputtest::readFile;

class CliChecks : public envlight::outputtest::OutputTestDir {};

void expectUsageError(const CliRun& r, const std::string& expected) {
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_EQ(lineCount(r.out), 1) << r.out;
    EXPECT_NE(r.out.find(expected), std::string::npos) << "expected \"" << expected << "\" in: " << r.out;
}

TEST_F(CliChecks, nonFiniteNumbersAreUsageErrors) {
    for (const char* v : {"nan", "inf", "-inf", "NaN"}) {
        expectUsageError(runCli(std::string("render builtin:sky:64x32 --fov ") + v + " -o " + path("r.png")), v);
        expectUsageError(runCli(std::string("render builtin:sky:64x32 --eye ") + v + ",1,1 -o " + path("r.png")), v);
        expectUsageError(runCli(std::string("--cpu lights builtin:sky:64x32 --format gltf --lux-per-unit ") + v), v);
        expectUsageError(runCli(std::string("compare a.exr b.exr --tolerance ") + v), v);
    }
    EXPECT_TRUE(files().empty());
}

TEST_F(CliChecks, aBadDeviceIndexIsAUsageErrorNamingIt) {
    expectUsageError(runCli("--cpu lights builtin:sky:64x32 --count 2", "ENVLIGHT_DEVICE=abc"), "'abc' is not a device index");
    expectUsageError(runCli("--cpu lights builtin:sky:64x32 --count 2", "ENVLIGHT_DEVICE=99999999999999"),
                     "'99999999999999' is not a device index");
    expectUsageError(runCli("--cpu lights builtin:sky:64x32 --count 2", "ENVLIGHT_DEVICE=-1"), "'-1' is not a device index");
    expectUsageError(runCli("--device 4294967296 --cpu lights builtin:sky:64x32 --count 2"), "not a device index");
    // A valid index parses (the CPU path needs no device at all).
    EXPECT_EQ(runCli("--cpu lights builtin:sky:64x32 --count 2", "ENVLIGHT_DEVICE=0").code, 0);
}

TEST_F(CliChecks, commandLineErrorsAreOneLine) {
    expectUsageError(runCli("--no-such-option"), "no-such-option");
    expectUsageError(runCli("lights builtin:sky:64x32 --count x"), "count");
    expectUsageError(runCli("lights"), "maps");
    expectUsageError(runCli("lights builtin:sky:64x32 --split dfs --count 5"), "power of two");
    expectUsageError(runCli("render builtin:sky:64x32 --method bogus -o x.png"), "bogus");
}

TEST_F(CliChecks, referenceWritesARealPngOrRefusesTheExtension) {
    const CliRun r = runCli("reference builtin:sky:64x32 --spp 1 --size 16x8 -q -o " + path("r.png"));
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_EQ(readFile(path("r.png")).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    const CliRun e = runCli("reference builtin:sky:64x32 --spp 1 --size 16x8 -q -o " + path("r.exr"));
    ASSERT_EQ(e.code, 0) << e.out;
    EXPECT_EQ(readFile(path("r.exr")).substr(0, 4), std::string("\x76\x2f\x31\x01", 4));
    expectUsageError(runCli("reference builtin:sky:64x32 --spp 1 --size 16x8 -q -o " + path("r.jpg")), ".exr");
    EXPECT_FALSE(fs::exists(path("r.jpg")));
}

TEST_F(CliChecks, thePixelLimitIsACommandLineOptionNamedInTheError) {
    const std::string map = std::string(ENVLIGHT_TEST_DATA) + "/studio.exr";
    const CliRun r = runCli("--max-pixels 1000 --cpu lights " + map + " --count 2");
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_EQ(lineCount(r.out), 1) << r.out;
    EXPECT_NE(r.out.find("--max-pixels"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("LoadOptions"), std::string::npos) << r.out;
    EXPECT_EQ(runCli("--max-pixels 100000000 --cpu lights " + map + " --count 2").code, 0);
    expectUsageError(runCli("--max-pixels 0 --cpu lights " + map), "max-pixels");
}

TEST_F(CliChecks, aSymlinkLoopInABatchFolderIsReportedAndTheBatchGoesOn) {
    fs::create_directory(path("maps"));
    fs::copy_file(std::string(ENVLIGHT_TEST_DATA) + "/studio.exr", path("maps/b_good.exr"));
    fs::create_symlink("a_loop.exr", path("maps/a_loop.exr"));          // a loop onto itself
    fs::create_symlink("missing.exr", path("maps/c_dangling.exr"));     // a dangling link
    const CliRun r = runCli("--cpu lights " + path("maps") + " --count 4 --out-dir " + path("out"));
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_NE(r.out.find("a_loop.exr"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("c_dangling.exr"), std::string::npos) << r.out;
    EXPECT_TRUE(fs::exists(path("out/b_good.json"))) << r.out;
    EXPECT_EQ(r.out.find("internal error"), std::string::npos) << r.out;
}

TEST_F(CliChecks, viewWithoutADisplaySaysSoAndExitsSix) {
    const CliRun r = runCli("view builtin:sky:64x32 --frames 1", "env -u DISPLAY -u WAYLAND_DISPLAY");
    EXPECT_EQ(r.code, 6) << r.out;
    EXPECT_NE(r.out.find("no display"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("xvfb-run"), std::string::npos) << r.out;
    EXPECT_EQ(lineCount(r.out), 1) << r.out;
}

// The bench's defaults name only built-in scenes: from an empty folder it renders (a tiny
// run), and a scene that does not load fails before the first render, writing nothing.
TEST_F(CliChecks, benchRenderDefaultsWorkFromAnyFolder) {
    const std::string small = "--counts 1 --ref-spp 2 --size 16x16 --repeat 1 --no-search";
    const CliRun r = runCli("bench render " + small + " --out-dir " + path("bench"), "cd " + path("") + " &&");
    EXPECT_EQ(r.code, 0) << r.out;
    for (const char* f : {"bench_render.md", "bench_render.csv", "contact_default.png", "contact_bench_scene.png",
                          "reference_bench_scene.exr"})
        EXPECT_TRUE(fs::exists(path("bench") + "/" + f)) << f << "\n" << r.out;
    const CliRun bad = runCli("bench render " + small + " --scenes builtin:default,missing.obj --out-dir " + path("b2"),
                              "cd " + path("") + " &&");
    EXPECT_EQ(bad.code, 1) << bad.out;
    EXPECT_NE(bad.out.find("missing.obj"), std::string::npos) << bad.out;
    EXPECT_EQ(bad.out.find("reference, 2 x"), std::string::npos) << "rendered before checking: " << bad.out;
    EXPECT_FALSE(fs::exists(path("b2/reference_default.exr")));
}

}  // namespace
