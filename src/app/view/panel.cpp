#include "app/view/panel.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace envlight::view {

int snapCount(int count, Split split, int maxCount) {
    count = std::clamp(count, 1, std::max(1, maxCount));
    if (split != Split::Dfs) return count;
    int p = 1 << int(std::lround(std::log2(double(count))));
    while (p > maxCount && p > 1) p >>= 1;
    return p;
}

namespace {

void sectionTitle(const char* title) {
    ImGui::Spacing();
    ImGui::TextColored(ImVec4(0.55f, 0.8f, 1.0f, 1.0f), "%s", title);
    ImGui::Separator();
}

void lightsSection(PanelState& s, const PanelInfo& info, QuadRenderer& quads, PanelLayout& layout) {
    sectionTitle("Lights");
    int method = s.method == Method::MedianCut ? 0 : 1;
    ImGui::RadioButton("median cut", &method, 0);
    ImGui::SameLine();
    ImGui::RadioButton("variance", &method, 1);
    s.method = method == 0 ? Method::MedianCut : Method::Variance;
    int split = s.split == Split::Greedy ? 0 : 1;
    ImGui::RadioButton("greedy (any N)", &split, 0);
    ImGui::SameLine();
    ImGui::RadioButton("dfs (2^k)", &split, 1);
    s.split = split == 0 ? Split::Greedy : Split::Dfs;

    // Logarithmic: 1..16 needs as much room as 64..1024. dfs snaps to powers of two, and the
    // step buttons move by one light (greedy) or a factor of two (dfs).
    const int maxCount = std::max(1, info.maxCount);
    int n = s.count;
    ImGui::SliderInt("lights", &n, 1, maxCount, "%d", ImGuiSliderFlags_Logarithmic | ImGuiSliderFlags_AlwaysClamp);
    if (ImGui::Button(" - ")) n = s.split == Split::Dfs ? n / 2 : n - 1;
    ImGui::SameLine();
    if (ImGui::Button(" + ")) n = s.split == Split::Dfs ? n * 2 : n + 1;
    ImGui::SameLine();
    ImGui::Text("N = %d of %d", snapCount(n, s.split, maxCount), maxCount);
    s.count = snapCount(n, s.split, maxCount);

    if (!info.irradiance.empty())
        ImGui::TextWrapped("irradiance %s%s", info.irradiance.c_str(), info.irradianceStale ? " (updating)" : "");

    // The map with its regions (green) and lights (red), at the preview's own size where it fits,
    // so its 1-pixel lines stay sharp.
    if (info.thumbnail >= 0 && quads.hasImage(info.thumbnail)) {
        const float avail = ImGui::GetContentRegionAvail().x;
        float w = float(quads.width(info.thumbnail)), h = float(quads.height(info.thumbnail));
        if (w > avail) h *= avail / w, w = avail;
        const ImVec2 p0 = ImGui::GetCursorScreenPos();
        const ImVec2 p1(std::floor(p0.x + w), std::floor(p0.y + h));
        ImGui::Dummy(ImVec2(w, h));
        quads.draw(ImGui::GetWindowDrawList(), info.thumbnail, p0, p1);
        layout.thumbMin = p0;
        layout.thumbMax = p1;
    }
}

void shadowSection(PanelState& s, const PanelInfo& info) {
    sectionTitle("Shadows");
    ImGui::Checkbox("soft shadows (PCSS)", &s.soft);
    int index = 0;
    for (size_t i = 0; i < kShadowResolutions.size(); ++i)
        if (kShadowResolutions[i] == s.shadowResolution) index = int(i);
    const char* names = "auto\0" "256\0" "512\0" "1024\0" "1536\0" "2048\0";
    ImGui::Combo("resolution", &index, names);
    s.shadowResolution = kShadowResolutions[size_t(index)];
    for (const std::string& n : info.notes) ImGui::TextWrapped("note: %s", n.c_str());
}

bool displaySection(PanelState& s) {
    sectionTitle("Display");
    ImGui::SliderFloat("exposure EV", &s.exposureEv, -12.0f, 12.0f, "%+.2f");
    ImGui::SameLine();
    const bool autoEv = ImGui::Button("auto");
    int curve = s.curve == ToneCurve::Aces ? 0 : 1;
    ImGui::RadioButton("ACES filmic", &curve, 0);
    ImGui::SameLine();
    ImGui::RadioButton("clamp", &curve, 1);
    s.curve = curve == 0 ? ToneCurve::Aces : ToneCurve::Clamp;
    ImGui::Checkbox("background (the map)", &s.background);
    return autoEv;
}

bool timingSection(const PanelInfo& info) {
    sectionTitle("Frame");
    const FrameTiming& t = info.timing;
    ImGui::Text("scene frame %.1f ms, UI %.0f frames/s", t.totalMs, info.fps);
    ImGui::Text("lights %.2f ms | shadow %.1f ms (%d maps)", t.lightsMs, t.shadowMs, t.shadowMaps);
    ImGui::Text("shading %.1f ms | render+read-back %.1f ms", t.shadingMs, t.renderMs);
    ImGui::Text("tone map %.1f ms | UI+present %.1f ms", t.tonemapMs, t.presentMs);
    bool full = false;
    if (info.divisor > 1) {
        ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.3f, 1.0f), "preview at 1/%d resolution", info.divisor);
        ImGui::SameLine();
        char label[64];
        if (info.fullResolutionMs > 0)
            std::snprintf(label, sizeof label, "full (~%.1f s)", info.fullResolutionMs / 1000.0);
        else
            std::snprintf(label, sizeof label, "full");
        full = ImGui::Button(label);
    }
    return full;
}

}  // namespace

PanelActions drawPanel(PanelState& s, const PanelInfo& info, QuadRenderer& quads, PanelLayout& layout) {
    PanelActions a;
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    // Fixed width, height from the contents (ImGui keeps it on screen).
    ImGui::SetNextWindowSizeConstraints(ImVec2(kPanelWidth, 0), ImVec2(kPanelWidth, 1e6f));
    ImGui::SetNextWindowBgAlpha(0.92f);
    ImGui::Begin("envlight view", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
    ImGui::PushItemWidth(200);
    ImGui::TextWrapped("map: %s", info.mapLabel.empty() ? "(none yet)" : info.mapLabel.c_str());
    ImGui::TextWrapped("scene: %s", info.sceneLabel.c_str());
    if (!info.loading.empty()) ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.3f, 1.0f), "%s", info.loading.c_str());
    if (!info.error.empty()) {
        ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + 320);
        ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.35f, 1.0f), "%s", info.error.c_str());
        ImGui::PopTextWrapPos();
    }
    const bool enter = ImGui::InputTextWithHint("##open", "map (.exr .hdr) or mesh (.obj .gltf .glb)", s.openPath.data(),
                                                s.openPath.size(), ImGuiInputTextFlags_EnterReturnsTrue);
    ImGui::SameLine();
    a.open = (ImGui::Button("Open") || enter) && s.openPath[0] != '\0';

    lightsSection(s, info, quads, layout);
    shadowSection(s, info);
    a.autoExposure = displaySection(s);
    a.fullResolution = timingSection(info);
    ImGui::TextDisabled("drag: left orbit, right pan, middle/wheel dolly");
    ImGui::TextDisabled("drop a map or mesh to open it | %s", info.device.c_str());
    ImGui::PopItemWidth();
    layout.panelMin = ImGui::GetWindowPos();
    layout.panelMax = ImVec2(layout.panelMin.x + ImGui::GetWindowSize().x, layout.panelMin.y + ImGui::GetWindowSize().y);
    ImGui::End();
    return a;
}

}  // namespace envlight::view
