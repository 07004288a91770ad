// The viewer's set-up, main loop and scripted (headless) mode.
#include "app/view/viewer.h"

#include <cstdio>

#include "app/camera_options.h"
#include "core/lights/light_slots.h"
#include "app/view/viewer_impl.h"
#include "core/frame.h"
#include "core/io/image_io.h"
#include "gpu/vk_check.h"

namespace envlight::view {

Viewer::Viewer(const ViewOptions& o, app::GlobalOptions& g) : opt_(o), g_(g) {
    ui_.count = o.counts.front();
    ui_.method = o.method;
    ui_.split = o.split;
    ui_.shadowResolution = o.shadowResolution;
    ui_.exposureEv = float(o.exposureEv);
    ui_.curve = o.curve;
    ui_.background = o.background;
    autoEvPending_ = o.autoExposure;
    // The mesh first: a bad --scene fails before any window opens.
    scene_ = app::loadSceneArg(o.scene, o.sceneOptions);
    for (const std::string& w : scene_.warnings) std::fprintf(stderr, "envlight: view: %s\n", w.c_str());

    window_ = std::make_unique<Window>(o.width, o.height, "envlight view");
    gpu::ContextOptions co;
    co.validation = g.validation;
    co.deviceIndex = g.device;
    co.instanceExtensions = Window::requiredInstanceExtensions();
    co.needGraphics = true;
    co.needSwapchain = true;
    ctx_ = gpu::createContext(co);
    ui_.soft = o.soft.value_or(ctx_->info.type != VK_PHYSICAL_DEVICE_TYPE_CPU);
    display_ = std::make_unique<Display>(*ctx_, *window_);
    sceneTexture_ = display_->quads().createTexture();
    thumbTexture_ = display_->quads().createTexture();
    if (!display_->prepare()) {
        // Not yet mapped (or started minimised): the orbit still needs an aspect ratio.
    }
    sceneChanged();
    makeRenderer();
    worker_ = std::make_unique<Worker>([] { glfwPostEmptyEvent(); });
}

Viewer::~Viewer() {
    worker_.reset();  // no result may arrive while the rest goes
}

void Viewer::waitForEvents() {
    // Poll while there is a frame to make; otherwise sleep until input or a worker result
    // (glfwPostEmptyEvent), waking now and then for ImGui's animations and the idle refinement.
    // Sleeping while a map loads or a set is evaluated leaves the cores to the worker.
    const bool renderable = map_ && !lights_.empty();
    const bool scripted = opt_.frames > 0;
    if (renderable && (sceneDirty_ || toneDirty_ || (scripted && scriptReady())))
        glfwPollEvents();
    else
        glfwWaitEventsTimeout(scripted ? 0.02 : 0.25);
}

bool Viewer::scriptReady() const {
    if (!map_ || !partition_ || partitionPending_ || !loading_.empty()) return false;
    if (partitionMethod_ != ui_.method || partitionSplit_ != ui_.split) return false;
    if (lightsFrom_ != partition_ || lightsCount_ != snapCount(ui_.count, partitionSplit_, maxCount(*partition_)))
        return false;
    if (analysisShown_ != analysisTicket_.load() || sceneDirty_ || hdr_.rgb.width <= 0) return false;
    if (framesSinceAnalysis_ < 2) return false;  // the panel has taken the new thumbnail's size
    return !opt_.exerciseWindow || exercisePhase_ >= 5;
}

// --exercise-window: resize, minimise, restore, resize back, once the first image is up. Under
// a window manager-less X server (Xvfb) iconify may be ignored; the resizes always happen.
void Viewer::scriptBeforeFrame() {
    if (!opt_.exerciseWindow || exercisePhase_ >= 5) return;
    if (exercisePhase_ == 0 && !(map_ && hdr_.rgb.width > 0)) return;
    if (exerciseWait_ > 0) {
        --exerciseWait_;
        return;
    }
    GLFWwindow* w = window_->handle();
    switch (exercisePhase_) {
        case 0: glfwSetWindowSize(w, opt_.width * 3 / 4, opt_.height * 3 / 4); break;
        case 1: glfwIconifyWindow(w); break;
        case 2: glfwRestoreWindow(w); break;
        case 3: glfwSetWindowSize(w, opt_.width, opt_.height); break;
        case 4: {
            int fw = 0, fh = 0;
            window_->framebufferSize(fw, fh);
            if ((fw != opt_.width || fh != opt_.height) && ++exerciseChecks_ < 200) return;
            std::printf("view: window exercised: %d swapchain (re)creations\n", display_->recreations());
            break;
        }
    }
    ++exercisePhase_;
    exerciseWait_ = 4;
}

bool Viewer::scriptAfterFrame(const Rgb8Image* shot) {
    if (++scriptFrames_ < opt_.frames) return true;
    const int count = lightsCount_;
    if (!opt_.screenshot.empty()) {
        if (!shot) {
            std::fprintf(stderr, "envlight: view: the window surface cannot be read back (no TRANSFER_SRC usage)\n");
            exitCode_ = app::kVulkanError;
            return false;
        }
        const std::string path = screenshotPath(opt_.screenshot, count, opt_.counts.size());
        try {
            writePng(path, *shot);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "envlight: %s\n", e.what());
            exitCode_ = app::kInputError;
            return false;
        }
        std::printf("view: wrote %s (%d lights, %dx%d)\n", path.c_str(), count, shot->width, shot->height);
    }
    std::printf("view: %d lights: %s\n", count, irradiance_.c_str());
    std::fflush(stdout);
    scriptFrames_ = 0;
    if (scriptIndex_ == 0 && !opt_.scriptOpen.empty()) open(opt_.scriptOpen);  // the drop path
    if (++scriptIndex_ >= opt_.counts.size()) return false;
    ui_.count = opt_.counts[scriptIndex_];
    return true;
}

void Viewer::printLayoutOnce() {
    if (layoutPrinted_) return;
    layoutPrinted_ = true;
    const VkExtent2D e = display_->extent();
    std::printf("view: layout window %u %u panel %.0f %.0f %.0f %.0f thumbnail %.0f %.0f %.0f %.0f\n", e.width, e.height,
                layout_.panelMin.x, layout_.panelMin.y, layout_.panelMax.x, layout_.panelMax.y, layout_.thumbMin.x,
                layout_.thumbMin.y, layout_.thumbMax.x, layout_.thumbMax.y);
}

int Viewer::run() {
    const bool scripted = opt_.frames > 0;
    requestMap(opt_.map);
    while (!window_->shouldClose()) {
        waitForEvents();
        const auto t0 = Clock::now();
        display_->waitPreviousFrame();  // before drain(): results may rewrite staging memory
        worker_->drain();
        for (const std::string& path : window_->takeDrops()) open(path);
        if (scriptFailed_) return app::kInputError;
        if (scripted && std::chrono::duration<double>(Clock::now() - start_).count() > opt_.timeoutSeconds) {
            std::fprintf(stderr, "envlight: view: scripted run timed out after %.0f s (%s)\n", opt_.timeoutSeconds,
                         loading_.empty() ? "waiting for the frames" : loading_.c_str());
            return app::kInputError;
        }
        if (scripted) scriptBeforeFrame();
        if (!display_->prepare()) continue;  // minimised: nothing to draw into

        const bool ready = scripted && scriptReady();  // state as of the start of this frame
        const bool lastOfCount = ready && scriptFrames_ + 1 >= opt_.frames;
        if (ready && !lastOfCount && opt_.orbitDegrees != 0) {
            OrbitCamera c = orbit_;
            c.yaw += opt_.orbitDegrees * kPi / 180.0;
            setCameraChecked(c);
        }
        if (lastOfCount) forceFull_ = true;  // screenshots and the final image: full resolution
        display_->beginUi();
        handleCamera();
        const PanelActions actions = drawPanel(ui_, panelInfo(), display_->quads(), layout_);
        applyPanel(actions);
        FrameTiming t;
        t.frame = frameNumber_++;
        updateLights(t);
        renderScene(t);
        toneMapScene(t);
        display_->quads().draw(ImGui::GetBackgroundDrawList(), sceneTexture_, ImVec2(0, 0), ImGui::GetIO().DisplaySize);

        const bool shoot = lastOfCount && !opt_.screenshot.empty();
        Rgb8Image shot;
        const auto tp = Clock::now();
        const bool shown = display_->endFrame(shoot ? &shot : nullptr);
        if (shown) ++framesSinceAnalysis_;
        t.presentMs = msSince(tp);
        t.totalMs = msSince(t0);
        const double sinceLast = msSince(lastFrame_);
        lastFrame_ = Clock::now();
        fps_ = 0.8 * fps_ + 0.2 * (1000.0 / std::max(sinceLast, 1e-3));
        if (t.rendered) {
            lastTiming_ = t;
            if (opt_.timing) std::printf("%s\n", t.line().c_str());
            // The goals' two kinds: camera-only frames and one-light slider steps.
            if (t.lightsChanged) stepFrames_.push_back(t);
            else if (t.cameraChanged) cameraFrames_.push_back(t);
        }
        if (ready && shown) {
            printLayoutOnce();
            if (!scriptAfterFrame(shoot ? &shot : nullptr)) break;
        }
    }
    if (opt_.timing) {
        std::printf("%s\n%s\n", summarize("camera-only frames", cameraFrames_).c_str(),
                    summarize("slider steps", stepFrames_).c_str());
    }
    if (ctx_->validationErrors > 0)
        std::fprintf(stderr, "envlight: view: %d Vulkan validation errors\n", ctx_->validationErrors.load());
    return exitCode_;
}

int runViewer(const ViewOptions& options, app::GlobalOptions& g) {
    Viewer v(options, g);
    return v.run();
}

}  // namespace envlight::view
