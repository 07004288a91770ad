#include "app/view/script.h"

#include <cstdio>

#include "app/common.h"
#include "app/view/display.h"
#include "app/view/window.h"  // (glfw3.h, after vulkan.h)
#include "core/io/file_read.h"

namespace envlight::view {

bool Script::timedOut() const {
    return active() && std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() >
                           opt_.timeoutSeconds;
}

// Under a window manager-less X server (Xvfb) iconify may be ignored; the resizes always happen.
void Script::beforeFrame(Window& window, const Display& display, bool haveImage) {
    if (!active() || exerciseDone()) return;
    if (exercisePhase_ == 0 && !haveImage) return;
    if (exerciseWait_ > 0) {
        --exerciseWait_;
        return;
    }
    GLFWwindow* w = window.handle();
    switch (exercisePhase_) {
        case 0: glfwSetWindowSize(w, opt_.width * 3 / 4, opt_.height * 3 / 4); break;
        case 1: glfwIconifyWindow(w); break;
        case 2: glfwRestoreWindow(w); break;
        case 3: glfwSetWindowSize(w, opt_.width, opt_.height); break;
        case 4: {
            int fw = 0, fh = 0;
            window.framebufferSize(fw, fh);
            if ((fw != opt_.width || fh != opt_.height) && ++exerciseChecks_ < 200) return;
            std::printf("view: window exercised: %d swapchain (re)creations\n", display.recreations());
            break;
        }
    }
    ++exercisePhase_;
    exerciseWait_ = 4;
}

bool Script::afterFrame(const Rgb8Image* shot, int lights, const std::string& irradiance, int& count, std::string& open) {
    if (++frames_ < opt_.frames) return true;
    if (!opt_.screenshot.empty()) {
        if (!shot) {
            std::fprintf(stderr, "envlight: view: the window surface cannot be read back (no TRANSFER_SRC usage)\n");
            exitCode_ = app::kVulkanError;
            return false;
        }
        const std::string path = screenshotPath(opt_.screenshot, lights, opt_.counts.size());
        try {
            writePng(path, *shot);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "envlight: %s\n", e.what());
            exitCode_ = app::kInputError;
            return false;
        }
        std::printf("view: wrote %s (%d lights, %dx%d)\n", printable(path).c_str(), lights, shot->width, shot->height);
    }
    std::printf("view: %d lights: %s\n", lights, irradiance.c_str());
    std::fflush(stdout);
    frames_ = 0;
    if (index_ == 0) open = opt_.scriptOpen;  // the drop path
    if (++index_ >= opt_.counts.size()) return false;
    count = opt_.counts[index_];
    return true;
}

void Script::record(const FrameTiming& t) {
    if (!t.rendered) return;
    if (opt_.timing) std::printf("%s\n", t.line().c_str());
    // The goals' two kinds: camera-only frames and one-light slider steps.
    if (t.lightsChanged) stepFrames_.push_back(t);
    else if (t.cameraChanged) cameraFrames_.push_back(t);
}

void Script::printSummary() const {
    if (!opt_.timing) return;
    std::printf("%s\n%s\n", summarize("camera-only frames", cameraFrames_).c_str(),
                summarize("slider steps", stepFrames_).c_str());
}

}  // namespace envlight::view
