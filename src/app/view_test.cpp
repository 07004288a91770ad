// `envlight view` in its scripted mode, as CI runs it: the built binary under xvfb-run with
// lavapipe, validation on, screenshots read back from the swapchain and checked here.
// xvfb-run is part of the dependencies (tools/install-deps.sh), so its absence fails the tests.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/io/stb.h"

namespace {

namespace fs = std::filesystem;

struct ViewRun {
    int code = -1;
    std::string out, err;
};

std::string slurp(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

// Whether xvfb-run is on PATH (its path read back through a pipe: no redirect to /dev/null).
bool haveXvfbRun() {
    FILE* p = popen("command -v xvfb-run", "r");
    if (!p) return false;
    char buf[256];
    while (fread(buf, 1, sizeof buf, p) > 0) {
    }
    return pclose(p) == 0;
}

fs::path testDir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("envlight_view_test_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// The viewer under a private X server: -a takes a free display number, searching from one that
// depends on the process (-n first, so -a searches from it), so that tests running in parallel
// (ctest -j) do not race for :99. `global`: options before the subcommand (--gpu, --cpu).
// `pathPrefix`: a folder put first on PATH (the regression test's slow rm).
//
// -noreset: by default Xvfb resets when its last client leaves and signals xvfb-run (SIGUSR1)
// again. If that signal lands while xvfb-run's EXIT trap runs, Debian 12's dash runs the USR1 trap
// and puts the script's exit status in place of the status of the command it interrupted, so a
// viewer that exits 1 makes xvfb-run's `rm -r` of its folder look failed: exit 5 ("problem while
// cleaning up temporary directory") instead of the viewer's 1, and the server is never killed.
// CI hit it once; XServerResetDuringXvfbRunsCleanup... below makes it happen every time.
ViewRun runView(const fs::path& dir, const std::string& args, const std::string& global = "",
                const fs::path& pathPrefix = {}) {
    const std::string server = std::to_string(100 + ::getpid() % 800);
    const std::string path = pathPrefix.empty() ? "" : "PATH='" + pathPrefix.string() + "':\"$PATH\" ";
    const std::string cmd = path + "ENVLIGHT_VALIDATION=1 timeout 120 xvfb-run -n " + server +
                            " -a -s '-noreset -screen 0 1280x800x24' " + std::string(ENVLIGHT_BINARY) + " " + global +
                            " view " + args + " > '" + (dir / "out.txt").string() + "' 2> '" + (dir / "err.txt").string() +
                            "'";
    ViewRun r;
    const int status = std::system(cmd.c_str());
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(dir / "out.txt");
    r.err = slurp(dir / "err.txt");
    return r;
}

struct Image {
    int w = 0, h = 0;
    std::vector<uint8_t> rgb;
    const uint8_t* at(int x, int y) const { return rgb.data() + (size_t(y) * size_t(w) + size_t(x)) * 3; }
};

Image load(const fs::path& p) {
    Image img;
    int n = 0;
    uint8_t* d = stbi_load(p.c_str(), &img.w, &img.h, &n, 3);
    if (d) {
        img.rgb.assign(d, d + size_t(img.w) * size_t(img.h) * 3);
        stbi_image_free(d);
    }
    return img;
}

struct Rect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool valid() const { return x1 > x0 && y1 > y0; }
};

// "view: layout window W H panel x0 y0 x1 y1 thumbnail x0 y0 x1 y1"
bool parseLayout(const std::string& out, Rect& panel, Rect& thumb) {
    const size_t at = out.find("view: layout window");
    if (at == std::string::npos) return false;
    std::istringstream s(out.substr(at + 19));
    int w, h;
    std::string p, t;
    s >> w >> h >> p >> panel.x0 >> panel.y0 >> panel.x1 >> panel.y1 >> t >> thumb.x0 >> thumb.y0 >> thumb.x1 >> thumb.y1;
    return bool(s) && p == "panel" && t == "thumbnail";
}

double stddev(const Image& img, const Rect& r) {
    double s = 0, s2 = 0;
    size_t n = 0;
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x)
            for (int c = 0; c < 3; ++c) {
                const double v = img.at(x, y)[c];
                s += v, s2 += v * v, ++n;
            }
    const double m = s / double(n);
    return std::sqrt(std::max(0.0, s2 / double(n) - m * m));
}

// Pixels of core/image/preview.h's colours: region lines (0, 255, 0), light markers (255, 0, 0).
int countColour(const Image& img, const Rect& r, int cr, int cg, int cb) {
    int n = 0;
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) {
            const uint8_t* p = img.at(x, y);
            n += std::abs(p[0] - cr) < 40 && std::abs(p[1] - cg) < 40 && std::abs(p[2] - cb) < 40;
        }
    return n;
}

double meanAbsDiff(const Image& a, const Image& b, const Rect& r) {
    double s = 0;
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x)
            for (int c = 0; c < 3; ++c) s += std::abs(int(a.at(x, y)[c]) - int(b.at(x, y)[c]));
    return s / (double(r.x1 - r.x0) * (r.y1 - r.y0) * 3);
}

void expectClean(const ViewRun& r) {
    EXPECT_EQ(r.code, 0) << r.out << r.err;
    EXPECT_EQ(r.err.find("validation"), std::string::npos) << r.err;
}

#define REQUIRE_XVFB() \
    if (!haveXvfbRun()) FAIL() << "xvfb-run not found: install xvfb and xauth (tools/install-deps.sh)"

// A small map and window keep lavapipe's frames short (the whole test well under 60 s).
const std::string kSmall = "builtin:sky:512x256 --size 640x400 --hard --shadow-res 256";

TEST(ViewCli, ScreenshotShowsSceneThumbnailAndPanelAndChangesWithCount) {
    REQUIRE_XVFB();
    const fs::path dir = testDir("counts");
    const ViewRun r = runView(dir, kSmall + " --frames 1 --count 1,24 --screenshot '" + (dir / "shot.png").string() + "'");
    expectClean(r);
    const Image one = load(dir / "shot_1.png"), many = load(dir / "shot_24.png");
    ASSERT_EQ(one.w, 640);
    ASSERT_EQ(one.h, 400);
    ASSERT_EQ(many.w, 640);
    Rect panel, thumb;
    ASSERT_TRUE(parseLayout(r.out, panel, thumb)) << r.out;
    ASSERT_TRUE(panel.valid() && thumb.valid()) << r.out;
    EXPECT_LE(panel.x1, 400);
    // The panel holds text and widgets; the thumbnail sits inside it.
    EXPECT_GT(stddev(one, panel), 20.0);
    EXPECT_TRUE(thumb.x0 >= panel.x0 && thumb.x1 <= panel.x1 && thumb.y0 >= panel.y0 && thumb.y1 <= panel.y1);
    // The thumbnail is the map with region lines (green) and light markers (red): 24 lights
    // have many more boundaries than 1 (which has none inside the map).
    const int greenOne = countColour(one, thumb, 0, 255, 0), greenMany = countColour(many, thumb, 0, 255, 0);
    EXPECT_GT(countColour(one, thumb, 255, 0, 0), 3);
    EXPECT_GT(countColour(many, thumb, 255, 0, 0), 24);
    EXPECT_GT(greenMany, greenOne + 200);
    EXPECT_GT(stddev(one, thumb), 10.0);
    // The scene (right of the panel) is rendered, and its shading changes with the lights.
    const Rect scene{panel.x1 + 4, 0, 640, 400};
    EXPECT_GT(stddev(one, scene), 10.0);
    EXPECT_GT(meanAbsDiff(one, many, scene), 1.0);
    EXPECT_NE(r.out.find("view: wrote"), std::string::npos);
}

TEST(ViewCli, ResizeMinimiseRestoreAreValidationClean) {
    REQUIRE_XVFB();
    const fs::path dir = testDir("window");
    const ViewRun r = runView(dir, kSmall + " --frames 2 --count 8 --exercise-window --screenshot '" +
                                   (dir / "after.png").string() + "'");
    expectClean(r);
    EXPECT_NE(r.out.find("view: window exercised"), std::string::npos) << r.out;
    const Image img = load(dir / "after.png");
    EXPECT_EQ(img.w, 640);  // back at the requested size
    EXPECT_EQ(img.h, 400);
}

// --specular lights renders the default scene's glossy sphere as the lights' highlights: a
// different frame from the default split-sum one, validation-clean either way.
TEST(ViewCli, SpecularOptionChangesTheGlossyShading) {
    REQUIRE_XVFB();
    const fs::path dir = testDir("specular");
    const std::string args = "builtin:sky:256x128 --size 320x200 --hard --shadow-res 128 --frames 1 --count 8 --screenshot '";
    const ViewRun split = runView(dir, args + (dir / "split.png").string() + "'");
    const ViewRun lights = runView(dir, args + (dir / "lights.png").string() + "' --specular lights");
    expectClean(split);
    expectClean(lights);
    const Image a = load(dir / "split.png"), b = load(dir / "lights.png");
    EXPECT_GT(meanAbsDiff(a, b, Rect{0, 0, a.w, a.h}), 0.0);
}

// The worker builds SATs and searches cuts on the viewer's GPU (its own context on the same
// device), as the command line does; on a CPU device only with --gpu, since there the CPU is faster.
TEST(ViewCli, SatsAndCutsRunOnTheGpuWhereTheCommandLineWouldUseIt) {
    REQUIRE_XVFB();
    const fs::path dir = testDir("gpu");
    const std::string args = "builtin:sky:256x128 --size 320x200 --hard --shadow-res 128 --frames 1 --count 8 --screenshot '" +
                             (dir / "gpu.png").string() + "'";
    const ViewRun gpu = runView(dir, args, "--gpu");
    expectClean(gpu);
    EXPECT_NE(gpu.out.find("view: builtin:sky:256x128 (256x128): SAT GPU "), std::string::npos) << gpu.out;
    EXPECT_NE(gpu.out.find("; cuts GPU\n"), std::string::npos) << gpu.out;
    EXPECT_EQ(load(dir / "gpu.png").w, 320);
    const ViewRun cpu = runView(dir, args, "--cpu");
    expectClean(cpu);
    EXPECT_NE(cpu.out.find("view: builtin:sky:256x128 (256x128): SAT CPU threaded double "), std::string::npos) << cpu.out;
    EXPECT_NE(cpu.out.find(" (--cpu); cuts CPU\n"), std::string::npos) << cpu.out;
    // The same light set either way: the irradiance error line agrees.
    const auto irradiance = [](const std::string& out) {
        const size_t at = out.find("view: 8 lights: ");
        return at == std::string::npos ? std::string("missing") : out.substr(at, out.find('\n', at) - at);
    };
    EXPECT_EQ(irradiance(gpu.out), irradiance(cpu.out));
}

TEST(ViewCli, AMapThatFailsToLoadKeepsThePreviousOne) {
    REQUIRE_XVFB();
    const fs::path dir = testDir("badmap");
    const fs::path bad = dir / "broken.exr";
    std::ofstream(bad) << "not an OpenEXR file";
    const ViewRun r = runView(dir, kSmall + " --frames 1 --count 4,5 --script-open '" + bad.string() + "' --screenshot '" +
                                   (dir / "s.png").string() + "'");
    expectClean(r);  // the viewer goes on with the previous map
    EXPECT_NE(r.err.find("broken.exr"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::exists(dir / "s_5.png"));
}

TEST(ViewCli, ScriptedRunWithUnloadableFirstMapFails) {
    REQUIRE_XVFB();
    const fs::path dir = testDir("nomap");
    const ViewRun r = runView(dir, "/nonexistent/map.exr --size 320x200 --frames 1");
    EXPECT_EQ(r.code, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("/nonexistent/map.exr"), std::string::npos) << r.err;
}

// The Xvfb reset (above runView) lands in xvfb-run's clean-up for sure when its rm is slow: an
// rm first on PATH that waits half a second. Without -noreset this exits 5, not the viewer's 1.
TEST(ViewCli, XServerResetDuringXvfbRunsCleanupKeepsTheViewersExitCode) {
    REQUIRE_XVFB();
    const fs::path dir = testDir("slowrm");
    const fs::path bin = dir / "bin";
    fs::create_directories(bin);
    std::ofstream(bin / "rm") << "#!/bin/sh\nsleep 0.5\nexec /bin/rm \"$@\"\n";
    fs::permissions(bin / "rm", fs::perms::owner_all);
    const ViewRun r = runView(dir, "/nonexistent/map.exr --size 320x200 --frames 1", "", bin);
    EXPECT_EQ(r.code, 1) << r.out << r.err;
    EXPECT_EQ(r.err.find("xvfb-run: error"), std::string::npos) << r.err;
}

TEST(ViewCli, BadOptionsExitTwoAndAnUnwritableScreenshotOneBeforeAnyWindowOpens) {
    // Checked before any window opens: no X server needed.
    const fs::path dir = testDir("usage");
    auto code = [&](const std::string& args) {
        const int status =
            std::system((std::string(ENVLIGHT_BINARY) + " view " + args + " > '" + (dir / "out.txt").string() + "' 2>&1").c_str());
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    };
    EXPECT_EQ(code("--split dfs --count 5 --frames 1"), 2);
    EXPECT_EQ(code("--count 0 --frames 1"), 2);
    EXPECT_EQ(code("--count 2000 --frames 1"), 2);
    EXPECT_EQ(code("--count 1,x --frames 1"), 2);
    EXPECT_EQ(code("--screenshot out.png"), 2);  // needs --frames
    EXPECT_EQ(code("--frames 1 --screenshot /nonexistent/dir/out.png"), 1);
    EXPECT_EQ(code("--interactive-scale 9"), 2);
    EXPECT_EQ(code("--specular mirror --frames 1"), 2);
}

}  // namespace
