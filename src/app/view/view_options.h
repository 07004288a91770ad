// Options of `envlight view` (cmd_view.cpp parses them).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/lights/cuts.h"
#include "core/lights/light_set.h"
#include "core/lights/refit.h"
#include "core/image/tonemap.h"
#include "core/scene/scene.h"
#include "core/render/shadow_setup.h"

namespace envlight::view {

struct ViewOptions {
    std::string map = "builtin:sky";
    std::string scene;  // empty or builtin:default: the embedded scene
    SceneLoadOptions sceneOptions;  // also for meshes opened later (drop, --script-open)
    int width = 1280, height = 720;
    // The light set's defaults are the core's (core/lights/light_set.h), as everywhere.
    std::vector<int> counts = {int(LightSetOptions{}.count)};  // the first is the slider's start; more: scripted steps
    Method method = LightSetOptions{}.method;
    Split split = LightSetOptions{}.split;
    Refit refit = LightSetOptions{}.refit;  // applied to every count
    // Soft (PCSS) or hard shadows; unset: hard on CPU devices (lavapipe), where soft shadows make
    // a frame markedly dearer (far more with --pcss-min-share 0), so the interactive resolution
    // would drop a step for them; soft elsewhere.
    std::optional<bool> soft;
    // --soft-sun / --no-soft-sun (gpu::RasterOptions::softConcentrated); unset: on GPUs only. On
    // lavapipe the sun's PCSS (32 taps for each of up to 3 maps) makes a 64-light hard frame
    // markedly dearer, so the interactive resolution would drop a step for it.
    std::optional<bool> softSun;
    double pcssMinShare = kDefaultPcssMinShare;  // --pcss-min-share: gpu::RasterOptions::pcssMinShare
    bool splitSum = true;  // --specular: gpu::RasterOptions::splitSum
    int shadowResolution = 512;  // 0: automatic
    bool autoExposure = true;
    double exposureEv = 0;
    ToneCurve curve = ToneCurve::Aces;
    bool background = true;

    // Responsiveness. While the camera or the light count changes, the scene renders at
    // window size / divisor: `interactiveScale` (1..8), or 0 for the smallest divisor whose
    // predicted frame fits interactiveBudgetMs. When input stops it is re-rendered at the
    // smallest divisor predicted within refineBudgetMs (full resolution on any real GPU; the
    // panel's "full" button and screenshots always render at full resolution).
    int interactiveScale = 0;
    double interactiveBudgetMs = 100;
    double refineBudgetMs = 1000;

    // Scripted (headless) mode: with frames > 0, render `frames` frames for each value of
    // `counts` once everything for it is ready, screenshot the last one, and exit.
    int frames = 0;
    std::string screenshot;   // out.png; several counts: out_<count>.png
    bool timing = false;      // per-frame timing lines + a summary
    double orbitDegrees = 0;  // scripted camera turn per frame (camera-only frames)
    bool exerciseWindow = false;  // resize / minimise / restore before the counts
    std::string scriptOpen;       // after the first count: open this file, as if dropped
    double timeoutSeconds = 300;
};

// Screenshot file for one count: `path` itself when there is one count, else path with
// "_<count>" before the extension (out.png -> out_16.png).
std::string screenshotPath(const std::string& path, int count, size_t countsTotal);

}  // namespace envlight::view
