#include "app/view/frame_timing.h"

#include <algorithm>
#include <cstdio>

namespace envlight::view {

std::string FrameTiming::line() const {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "view: frame %d: %d lights, 1/%d res%s%s | lights %.2f ms | render %.1f ms (shadow %.1f ms, %d maps; shading "
                  "%.1f ms) | tonemap %.1f ms | ui+present %.1f ms | total %.1f ms",
                  frame, lights, divisor, lightsChanged ? " [step]" : "", cameraChanged ? " [camera]" : "", lightsMs, renderMs,
                  shadowMs, shadowMaps, shadingMs, tonemapMs, presentMs, totalMs);
    return buf;
}

namespace {

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

std::string summarize(const std::string& kind, const std::vector<FrameTiming>& frames) {
    if (frames.empty()) return "view: " + kind + ": none";
    auto col = [&](double FrameTiming::*m) {
        std::vector<double> v;
        for (const FrameTiming& f : frames) v.push_back(f.*m);
        return v;
    };
    const std::vector<double> total = col(&FrameTiming::totalMs);
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "view: %s (%zu): total median %.1f ms, max %.1f ms | medians: lights %.2f ms, render %.1f ms "
                  "(shadow %.1f ms, shading %.1f ms), tonemap %.1f ms, ui+present %.1f ms",
                  kind.c_str(), frames.size(), median(total), *std::max_element(total.begin(), total.end()),
                  median(col(&FrameTiming::lightsMs)), median(col(&FrameTiming::renderMs)),
                  median(col(&FrameTiming::shadowMs)), median(col(&FrameTiming::shadingMs)),
                  median(col(&FrameTiming::tonemapMs)), median(col(&FrameTiming::presentMs)));
    return buf;
}

}  // namespace envlight::view
