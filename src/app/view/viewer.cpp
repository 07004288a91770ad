// The viewer's set-up and main loop (the scripted mode's steps are script.h's).
#include "app/view/viewer.h"

#include <cstdio>

#include "app/camera_options.h"
#include "core/lights/light_slots.h"
#include "gpu/lights/gpu_tables.h"
#include "app/view/viewer_impl.h"
#include "core/frame.h"
#include "core/io/image_io.h"
#include "gpu/vk/vk_check.h"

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
    if (const std::string why = app::cpuPathReason(g, *ctx_); !why.empty()) {
        lightTables_ = std::make_unique<CpuTableBuilder>(why);
    } else {
        workerCtx_ = gpu::createDeviceContext(*ctx_);
        workerSat_ = std::make_unique<gpu::GpuSatBuilder>(*workerCtx_);
        lightTables_ = std::make_unique<gpu::GpuTableBuilder>(*workerCtx_, *workerSat_);
    }
    ui_.soft = o.soft.value_or(ctx_->info.type != VK_PHYSICAL_DEVICE_TYPE_CPU);
    display_ = std::make_unique<Display>(*ctx_, *window_);
    sceneTexture_ = display_->quads().createTexture(true);
    thumbTexture_ = display_->quads().createTexture(false);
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
    if (renderable && (sceneDirty_ || toneDirty_ || script_.ready(settled())))
        glfwPollEvents();
    else
        glfwWaitEventsTimeout(script_.active() ? 0.02 : 0.25);
}

bool Viewer::settled() const {
    if (!map_ || !partition_ || partitionPending_ || !loading_.empty()) return false;
    if (partitionMethod_ != ui_.method || partitionSplit_ != ui_.split) return false;
    if (lightsFrom_ != partition_ || lightsCount_ != snapCount(ui_.count, partitionSplit_, maxCount(*partition_)))
        return false;
    if (analysisShown_ != analysisTicket_.load() || sceneDirty_ || hdr_.rgb.width <= 0) return false;
    return framesSinceAnalysis_ >= 2;  // the panel has taken the new thumbnail's size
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
    requestMap(opt_.map);
    while (!window_->shouldClose()) {
        waitForEvents();
        const auto t0 = Clock::now();
        display_->waitPreviousFrame();  // before drain(): results may rewrite staging memory
        worker_->drain();
        for (const std::string& path : window_->takeDrops()) open(path);
        if (scriptFailed_) return app::kInputError;
        if (script_.timedOut()) {
            std::fprintf(stderr, "envlight: view: scripted run timed out after %.0f s (%s)\n", opt_.timeoutSeconds,
                         loading_.empty() ? "waiting for the frames" : loading_.c_str());
            return app::kInputError;
        }
        script_.beforeFrame(*window_, *display_, map_ && hdr_.rgb.width > 0);
        if (!display_->prepare()) continue;  // minimised: nothing to draw into

        const bool ready = script_.ready(settled());  // state as of the start of this frame
        const bool lastOfCount = script_.lastOfCount(ready);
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
        if (t.rendered) lastTiming_ = t;
        script_.record(t);
        if (ready && shown) {
            printLayoutOnce();
            std::string toOpen;
            const bool more = script_.afterFrame(shoot ? &shot : nullptr, lightsCount_, irradiance_, ui_.count, toOpen);
            if (!toOpen.empty()) open(toOpen);
            if (!more) break;
        }
    }
    script_.printSummary();
    // (The worker's device reports through ctx_'s messenger, into ctx_'s counts.)
    if (ctx_->validationErrors > 0)
        std::fprintf(stderr, "envlight: view: %d Vulkan validation errors\n", ctx_->validationErrors.load());
    return script_.exitCode();
}

int runViewer(const ViewOptions& options, app::GlobalOptions& g) {
    Viewer v(options, g);
    return v.run();
}

}  // namespace envlight::view
