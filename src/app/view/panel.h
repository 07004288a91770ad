// The viewer's Dear ImGui panel: what it edits (PanelState), what it shows (PanelInfo), and the
// one-shot requests it makes (PanelActions). Drawing only; the viewer applies the changes.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <imgui.h>

#include "app/view/frame_timing.h"
#include "app/view/quads.h"
#include "core/lights/cuts.h"
#include "core/lights/light_set.h"
#include "core/image/tonemap.h"

namespace envlight::view {

constexpr int kPanelWidth = 340;  // window pixels

// Shadow resolutions offered; 0 = the renderer's automatic choice (autoShadowResolution).
inline constexpr std::array<int, 6> kShadowResolutions = {0, 256, 512, 1024, 1536, 2048};

struct PanelState {
    // Set from ViewOptions at start-up; these are the core's defaults (core/lights/light_set.h).
    int count = int(LightSetOptions{}.count);
    Method method = LightSetOptions{}.method;
    Split split = LightSetOptions{}.split;
    bool soft = true;
    int shadowResolution = 512;
    float exposureEv = 0;
    ToneCurve curve = ToneCurve::Aces;
    bool background = true;
    std::array<char, 1024> openPath{};
};

struct PanelInfo {
    std::string mapLabel, sceneLabel, device;
    std::string loading;  // non-empty while the worker loads or generates ("loading city.exr ...")
    std::string error;    // the last failure (a map or mesh that did not load), kept until the next success
    std::vector<std::string> notes;
    int maxCount = 1024;          // what the current partition yields
    std::string irradiance;       // "rel-RMS 0.0123, max 0.045, bias ..."
    bool irradianceStale = false; // being recomputed for the current set
    int thumbnail = -1;           // QuadRenderer texture id, -1 until the first preview
    FrameTiming timing;           // the last frame that rendered the scene
    double fps = 0;
    int divisor = 1;              // the scene image is window size / divisor (interactive preview)
    double fullResolutionMs = 0;  // predicted time of a full-resolution frame, 0 if unknown
};

struct PanelActions {
    bool open = false;          // load openPath (a map, or a mesh by extension)
    bool autoExposure = false;  // recompute the exposure from the current image
    bool fullResolution = false;  // render the current view at full resolution now
};

// Window-pixel rectangles of the panel and the thumbnail (printed by scripted runs for tests).
struct PanelLayout {
    ImVec2 panelMin{0, 0}, panelMax{0, 0}, thumbMin{0, 0}, thumbMax{0, 0};
};

PanelActions drawPanel(PanelState& state, const PanelInfo& info, QuadRenderer& quads, PanelLayout& layout);

// dfs gives 2^k lights: the nearest power of two (in log terms) within 1..maxCount.
int snapCount(int count, Split split, int maxCount);

}  // namespace envlight::view
