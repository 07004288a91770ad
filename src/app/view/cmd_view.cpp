// `envlight view [MAP] [--scene FILE]`: the interactive viewer (docs/viewer.md), and its
// scripted mode for CI (--frames, --screenshot, --count LIST, --timing).
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "app/camera_options.h"
#include "app/cli_util.h"
#include "app/lightset.h"
#include "app/commands.h"
#include "app/view/map_data.h"
#include "app/view/viewer.h"

namespace envlight::app {

namespace {

struct ViewCliOptions {
    std::string map = "builtin:sky";
    std::string scene;
    SceneLoadOptions sceneOptions;
    std::string size = "1280x720";
    std::string counts = std::to_string(LightSetOptions{}.count);
    app::LightSetArgs set;  // --count is a list here: set.count is unused
    bool hard = false, soft = false, softSun = false, noSoftSun = false;
    double pcssMinShare = kDefaultPcssMinShare;
    std::string specular = "split-sum";
    int shadowRes = 512;
    std::string exposure = "auto";
    std::string tonemap = "aces";
    bool noBackground = false;
    int frames = 0;
    std::string screenshot;
    bool timing = false;
    double orbit = 0;
    bool exercise = false;
    std::string scriptOpen;
    double timeout = 300;
    std::string interactiveScale = "auto";
    double interactiveBudget = 100;
    double refineBudget = 1000;
};

// "1,16,256" and ranges "64-72" (every integer), in the given order.
std::vector<int> parseCounts(const std::string& s) {
    std::vector<int> out;
    size_t at = 0;
    while (at <= s.size()) {
        const size_t comma = std::min(s.find(',', at), s.size());
        const std::string item = s.substr(at, comma - at);
        int a = 0, b = 0;
        char dash = 0, extra = 0;
        const int n = std::sscanf(item.c_str(), "%d%c%d%c", &a, &dash, &b, &extra);
        if (n == 1 && item.find_first_not_of("0123456789") == std::string::npos) {
            out.push_back(a);
        } else if (n == 3 && dash == '-' && a <= b && b - a <= 4096) {
            for (int k = a; k <= b; ++k) out.push_back(k);
        } else {
            throw std::invalid_argument("--count: '" + item + "' is not a number or a range A-B");
        }
        at = comma + 1;
    }
    return out;
}

int runView(const ViewCliOptions& o, GlobalOptions& g) {
    view::ViewOptions v;
    v.map = o.map;
    v.scene = o.scene;
    v.sceneOptions = o.sceneOptions;
    parseSize(o.size, v.width, v.height);
    v.counts = parseCounts(o.counts);
    app::LightSetArgs first = o.set;
    first.count = 1;  // the counts are checked below, each
    const LightSetOptions lo = first.options();
    v.method = lo.method;
    v.split = lo.split;
    v.refit = lo.refit;
    for (int c : v.counts) {
        if (c < 1 || c > view::kMaxLights)
            throw std::invalid_argument("--count: " + std::to_string(c) + " is outside 1.." + std::to_string(view::kMaxLights));
        checkLightCount(c, v.split);
    }
    if (o.hard || o.soft) v.soft = o.soft;
    if (o.softSun || o.noSoftSun) v.softSun = o.softSun;
    v.pcssMinShare = o.pcssMinShare;
    v.splitSum = o.specular == "split-sum";
    v.shadowResolution = o.shadowRes;
    v.autoExposure = !parseExposure(o.exposure, 12, v.exposureEv);
    v.curve = o.tonemap == "clamp" ? ToneCurve::Clamp : ToneCurve::Aces;
    v.background = !o.noBackground;
    v.frames = o.frames;
    v.screenshot = o.screenshot;
    v.timing = o.timing;
    v.orbitDegrees = o.orbit;
    v.exerciseWindow = o.exercise;
    v.scriptOpen = o.scriptOpen;
    v.timeoutSeconds = o.timeout;
    if (o.interactiveScale != "auto") {
        char* end = nullptr;
        const long d = std::strtol(o.interactiveScale.c_str(), &end, 10);
        if (end == o.interactiveScale.c_str() || *end != '\0' || d < 1 || d > 8)
            throw std::invalid_argument("--interactive-scale: '" + o.interactiveScale + "' is not auto or 1..8");
        v.interactiveScale = int(d);
    }
    v.interactiveBudgetMs = o.interactiveBudget;
    v.refineBudgetMs = o.refineBudget;
    if (!v.screenshot.empty()) {
        if (v.frames <= 0) throw std::invalid_argument("--screenshot needs --frames K (the scripted mode)");
        namespace fs = std::filesystem;
        if (fs::path(v.screenshot).extension() != ".png")
            throw std::invalid_argument("--screenshot " + v.screenshot + ": must end in .png");
        // Several counts write FILE_<count>.png beside it; the folder is the same.
        checkOutputs({v.screenshot}, {v.map, v.scene});
    }
    return view::runViewer(v, g);
}

}  // namespace

void addViewCommand(CLI::App& app, GlobalOptions& g, int& exitCode) {
    static ViewCliOptions o;
    auto* cmd = app.add_subcommand("view", "Interactive viewer: the scene under N lights of a map, with a light-count slider");
    app::addMapLayoutOptions(cmd, g);
    cmd->add_option("MAP", o.map, "Environment map (.exr, .hdr, .pfm, any layout: --projection), or builtin:sky[:WxH]")->capture_default_str();
    addSceneOptions(cmd, o.scene, o.sceneOptions);
    cmd->add_option("--size", o.size, "Window size WxH")->capture_default_str();
    cmd->add_option("--count,-n", o.counts,
                    "Lights (1..1024); a list '1,16,256' or range '64-72' steps through them in the scripted mode")
        ->capture_default_str();
    app::addLightSetOptions(cmd, o.set, false, false);
    auto* soft = cmd->add_flag("--soft", o.soft, "Soft shadows (PCSS; default except on CPU devices such as lavapipe)");
    cmd->add_flag("--hard", o.hard, "Hard shadows: one 2x2 PCF tap per light (default on CPU devices; see --soft-sun)")
        ->excludes(soft);
    auto* softSun = cmd->add_flag("--soft-sun", o.softSun,
                                  "With hard shadows: PCSS for the maps of the map's concentrated part (the sun), from "
                                  "finer maps of their own, and its glint over its disc (default except on CPU devices)");
    addNoSoftSunOption(cmd, o.noSoftSun)->excludes(softSun);
    addPcssMinShareOption(cmd, o.pcssMinShare);
    app::addSpecularOption(cmd, o.specular);
    cmd->add_option("--shadow-res", o.shadowRes, "Shadow map resolution; 0: automatic (the renderer's)")
        ->check(CLI::Range(0, 16384))
        ->capture_default_str();
    cmd->add_option("--exposure", o.exposure, "Exposure in EV stops, or auto")->capture_default_str();
    cmd->add_option("--tonemap", o.tonemap, "aces or clamp")->check(CLI::IsMember({"aces", "clamp"}))->capture_default_str();
    cmd->add_flag("--no-background", o.noBackground, "Grey instead of the map behind the scene");
    cmd->add_option("--interactive-scale", o.interactiveScale,
                    "While the camera or light count changes, render at 1/D resolution: auto (fit --interactive-budget) or 1..8")
        ->capture_default_str();
    cmd->add_option("--interactive-budget", o.interactiveBudget, "Target ms per frame while interacting (auto scale)")
        ->check(finiteNumber())
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    cmd->add_option("--refine-budget", o.refineBudget,
                    "When input stops, re-render at the finest resolution predicted within this many ms")
        ->check(finiteNumber())
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    cmd->add_option("--frames", o.frames, "Scripted mode: frames per --count value once ready, then exit")
        ->check(CLI::Range(1, 1000000));
    cmd->add_option("--screenshot", o.screenshot,
                    "Scripted mode: PNG of the window after the last frame of each count (several counts: FILE_<count>.png)");
    cmd->add_flag("--timing", o.timing, "Print per-frame timings and a summary");
    cmd->add_option("--orbit", o.orbit, "Scripted mode: turn the camera by this many degrees per frame")
        ->check(finiteNumber());
    cmd->add_flag("--exercise-window", o.exercise, "Scripted mode: resize, minimise and restore the window first");
    cmd->add_option("--script-open", o.scriptOpen,
                    "Scripted mode: after the first count, open FILE as if it had been dropped on the window");
    cmd->add_option("--timeout", o.timeout, "Scripted mode: give up (exit 1) after this many seconds")
        ->check(finiteNumber())
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    cmd->callback([&g, &exitCode] { exitCode = runView(o, g); });
}

}  // namespace envlight::app
