// `envlight render` as a user runs it: outputs by extension, timings, one-line errors with the
// documented exit codes, and never a partial or stale output file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "app/cli_test_util.h"
#include "core/io/envmap_io.h"
#include "core/image/image_compare.h"

namespace {

using envlight::testing::CliRun;
using envlight::testing::lineCount;
using envlight::testing::runCli;
namespace fs = std::filesystem;

struct TempDir {
    fs::path path;
    TempDir() {
        path = fs::temp_directory_path() /
               ("envlight_render_cli_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() { fs::remove_all(path); }
    std::string file(const std::string& name) const { return (path / name).string(); }
    std::string write(const std::string& name, const std::string& text) const {
        std::ofstream(path / name) << text;
        return file(name);
    }
};

// Lines of an error message, not counting CLI11's "Run with --help" hint after usage errors.
int errorLines(const std::string& out) {
    const std::string hint = "Run with --help for more information.\n";
    std::string s = out;
    for (size_t p; (p = s.find(hint)) != std::string::npos;) s.erase(p, hint.size());
    return lineCount(s);
}

const char* kSmall = "builtin:sky:128x64 --count 8 --size 64x36 --shadow-res 128";

TEST(RenderCli, writesLinearExrWithGeometryAlphaAndTonemappedPngAndPrintsTimings) {
    TempDir dir;
    const CliRun exr = runCli(std::string("render ") + kSmall + " -o " + dir.file("out.exr"));
    ASSERT_EQ(exr.code, 0) << exr.out;
    EXPECT_NE(exr.out.find("shadow pass"), std::string::npos) << exr.out;
    EXPECT_NE(exr.out.find("shading pass"), std::string::npos) << exr.out;
    EXPECT_NE(exr.out.find("lights "), std::string::npos) << exr.out;
    const envlight::RgbaImage img = envlight::readExrRgba(dir.file("out.exr"));
    EXPECT_EQ(img.rgb.width, 64);
    EXPECT_EQ(img.rgb.height, 36);
    ASSERT_EQ(img.alpha.size(), 64u * 36u);
    int geometry = 0;
    for (float a : img.alpha) geometry += a > 0.5f;
    EXPECT_GT(geometry, 64 * 36 / 2);  // the default view is mostly ground and objects
    EXPECT_LT(geometry, 64 * 36);      // and shows some sky

    const CliRun png = runCli(std::string("render ") + kSmall + " --hard --exposure -4.5 -o " + dir.file("out.png"));
    ASSERT_EQ(png.code, 0) << png.out;
    EXPECT_NE(png.out.find("-4.50 EV"), std::string::npos) << png.out;
    std::ifstream f(dir.file("out.png"), std::ios::binary);
    char sig[8] = {};
    f.read(sig, 8);
    EXPECT_EQ(std::string(sig + 1, 3), "PNG");
}

TEST(RenderCli, badInputsFailWithOneLineTheDocumentedCodeAndNoOutputFile) {
    TempDir dir;
    const std::string out = dir.file("out.png");
    const std::string broken = dir.write("broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
    const std::string empty = dir.write("empty.obj", "# no faces\nv 0 0 0\n");
    const std::string text = dir.write("scene.txt", "not a scene");
    struct Case {
        std::string args;
        int code;
        const char* says;
    };
    const Case cases[] = {
        {"--scene " + dir.file("missing.obj"), 1, "missing.obj"},
        {"--scene " + broken, 1, "broken.obj"},
        {"--scene " + empty, 1, "no triangles"},
        {"--scene " + text, 1, "unsupported"},
        {"--eye -1.7,0.8,0.6", 1, "inside closed mesh"},  // the sphere's centre
        {"--eye 1,2,3 --target 1,2,3", 1, "same point"},
        {"--fov 0", 2, "fov"},
        {"--fov 180", 2, "fov"},
        {"--size 0x10", 2, "size"},
        {"--count 0", 2, "count"},
        {"--exposure bright", 2, "exposure"},
        {"--soft --hard", 2, "excludes"},
        {"--pcss-min-share 1.5", 2, "pcss-min-share"},
        {"--pcss-min-share nan", 2, "pcss-min-share"},
        {"--pixel-filter gauss", 2, "pixel-filter"},
        {"--pixel-filter", 2, "pixel-filter"},
    };
    for (const Case& c : cases) {
        const CliRun r = runCli(std::string("render ") + kSmall + " " + c.args + " -o " + out);
        EXPECT_EQ(r.code, c.code) << c.args << ": " << r.out;
        EXPECT_EQ(errorLines(r.out), 1) << c.args << ": " << r.out;
        EXPECT_NE(r.out.find(c.says), std::string::npos) << c.args << ": " << r.out;
        EXPECT_FALSE(fs::exists(out)) << c.args;
    }
    // Output problems: an unknown extension is a usage error; an unwritable folder bad output.
    const CliRun ext = runCli(std::string("render ") + kSmall + " -o " + dir.file("out.jpg"));
    EXPECT_EQ(ext.code, 2) << ext.out;
    EXPECT_FALSE(fs::exists(dir.file("out.jpg")));
    const CliRun folder = runCli(std::string("render ") + kSmall + " -o " + dir.file("nowhere/out.exr"));
    EXPECT_EQ(folder.code, 1) << folder.out;
    EXPECT_EQ(errorLines(folder.out), 1) << folder.out;
    // A missing map.
    const CliRun map = runCli("render " + dir.file("nomap.exr") + " -o " + out);
    EXPECT_EQ(map.code, 1) << map.out;
    EXPECT_FALSE(fs::exists(out));
    // Nothing but the outputs we asked for was left behind (no temporaries).
    for (const auto& e : fs::directory_iterator(dir.path)) {
        const std::string name = e.path().filename().string();
        EXPECT_TRUE(name == "broken.obj" || name == "empty.obj" || name == "scene.txt") << name;
    }
}

TEST(RenderCli, lowersAShadowResolutionThatDoesNotFitAndSaysSo) {
    TempDir dir;
    const CliRun r = runCli("render builtin:sky:64x32 --count 64 --size 16x9 --shadow-res 16384 -o " + dir.file("o.exr"));
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("note: shadow maps lowered from 16384 to"), std::string::npos) << r.out;
}

TEST(RenderCli, rendersAnObjSceneWithItsMaterials) {
    TempDir dir;
    dir.write("m.mtl", "newmtl red\nKd 0.9 0.1 0.1\nPr 0.5\n");
    const std::string obj = dir.write("quad.obj",
                                      "mtllib m.mtl\nv -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\n"
                                      "usemtl red\nf 1 2 3 4\n");
    const CliRun r = runCli("render builtin:sky:64x32 --count 4 --size 32x32 --shadow-res 64 --scene " + obj +
                            " --eye 0,3,0.01 --target 0,0,0 --fov 40 -o " + dir.file("q.exr"));
    ASSERT_EQ(r.code, 0) << r.out;
    const envlight::RgbaImage img = envlight::readExrRgba(dir.file("q.exr"));
    const float* centre = img.rgb.pixel(16, 16);
    EXPECT_EQ(img.alpha[16 * 32 + 16], 1.0f);
    EXPECT_GT(centre[0], 3 * centre[1]);  // red
}

}  // namespace

namespace {

// --specular: split-sum (the default) and lights render the default scene's glossy sphere and
// gold torus differently; anything else is a usage error.
TEST(RenderCli, specularOptionChoosesSplitSumOrTheLightsLobes) {
    TempDir dir;
    const CliRun a = runCli(std::string("render ") + kSmall + " -o " + dir.file("split.exr"));
    const CliRun b = runCli(std::string("render ") + kSmall + " --specular lights -o " + dir.file("lights.exr"));
    ASSERT_EQ(a.code, 0) << a.out;
    ASSERT_EQ(b.code, 0) << b.out;
    const envlight::RgbaImage s = envlight::readExrRgba(dir.file("split.exr"));
    const envlight::RgbaImage l = envlight::readExrRgba(dir.file("lights.exr"));
    EXPECT_NE(s.rgb.rgb, l.rgb.rgb);
    const CliRun c = runCli(std::string("render ") + kSmall + " --specular split-sum -o " + dir.file("again.exr"));
    ASSERT_EQ(c.code, 0) << c.out;
    EXPECT_EQ(envlight::readExrRgba(dir.file("again.exr")).rgb.rgb, s.rgb.rgb);  // the default, deterministic
    const CliRun bad = runCli(std::string("render ") + kSmall + " --specular mirror -o " + dir.file("bad.exr"));
    EXPECT_EQ(bad.code, 2) << bad.out;
    EXPECT_FALSE(fs::exists(dir.file("bad.exr")));
}

// --pcss-min-share: with soft shadows the render says how many maps got one tap; share 0 gives
// every map PCSS, share 1 one tap to all 8 but the sun's (the concentrated part's map keeps its
// own PCSS loop), and the images differ; hard shadows ignore it.
TEST(RenderCli, pcssMinShareSaysWhichMapsGetOneTapAndChangesOnlySoftImages) {
    TempDir dir;
    const std::string base = std::string("render ") + kSmall + " --soft";
    const CliRun none = runCli(base + " --pcss-min-share 0 -o " + dir.file("none.exr"));
    const CliRun all = runCli(base + " --pcss-min-share 1 -o " + dir.file("all.exr"));
    ASSERT_EQ(none.code, 0) << none.out;
    ASSERT_EQ(all.code, 0) << all.out;
    EXPECT_NE(none.out.find("soft: "), std::string::npos) << none.out;
    EXPECT_EQ(none.out.find("one 2x2 PCF tap for the"), std::string::npos) << none.out;
    EXPECT_NE(all.out.find("one 2x2 PCF tap for the 7 under 100 % of the light"), std::string::npos) << all.out;
    EXPECT_NE(envlight::readExrRgba(dir.file("none.exr")).rgb.rgb, envlight::readExrRgba(dir.file("all.exr")).rgb.rgb);
    const CliRun h0 = runCli(std::string("render ") + kSmall + " --hard --pcss-min-share 0 -o " + dir.file("h0.exr"));
    const CliRun h1 = runCli(std::string("render ") + kSmall + " --hard --pcss-min-share 1 -o " + dir.file("h1.exr"));
    ASSERT_EQ(h0.code, 0) << h0.out;
    ASSERT_EQ(h1.code, 0) << h1.out;
    EXPECT_EQ(envlight::readExrRgba(dir.file("h0.exr")).rgb.rgb, envlight::readExrRgba(dir.file("h1.exr")).rgb.rgb);
}

// --pixel-filter: centre (pixel centres, one shading per pixel) and box (2x2 pixel centres per pixel)
// give different images, the render says which it used, and box's silhouettes blend (alpha
// between 0 and 1) where centre's are 0 or 1.
TEST(RenderCli, pixelFilterBoxShadesFourSamplesPerPixelAndSaysSo) {
    TempDir dir;
    const CliRun c = runCli(std::string("render ") + kSmall + " --pixel-filter centre -o " + dir.file("centre.exr"));
    const CliRun b = runCli(std::string("render ") + kSmall + " --pixel-filter box -o " + dir.file("box.exr"));
    ASSERT_EQ(c.code, 0) << c.out;
    ASSERT_EQ(b.code, 0) << b.out;
    EXPECT_NE(b.out.find("box pixel filter, 4 pixel centres per pixel"), std::string::npos) << b.out;
    EXPECT_EQ(c.out.find("box pixel filter"), std::string::npos) << c.out;
    const envlight::RgbaImage ci = envlight::readExrRgba(dir.file("centre.exr"));
    const envlight::RgbaImage bi = envlight::readExrRgba(dir.file("box.exr"));
    EXPECT_NE(ci.rgb.rgb, bi.rgb.rgb);
    int centreBlends = 0, boxBlends = 0;
    for (size_t k = 0; k < ci.alpha.size(); ++k) {
        centreBlends += ci.alpha[k] > 0.0f && ci.alpha[k] < 1.0f;
        boxBlends += bi.alpha[k] > 0.0f && bi.alpha[k] < 1.0f;
    }
    EXPECT_EQ(centreBlends, 0);
    EXPECT_GT(boxBlends, 10);
}

}  // namespace
