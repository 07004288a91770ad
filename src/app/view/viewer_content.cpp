// What the viewer shows: maps and meshes (loaded on the worker), nested light sets, rendering,
// tone mapping and the orbit camera. See viewer_impl.h for the threading rules.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include "app/view/viewer_impl.h"
#include "core/image/filmic.h"
#include "core/image/preview.h"
#include "core/io/file_read.h"
#include "core/lights/light_slots.h"
#include "core/parallel.h"

namespace envlight::view {

namespace {

// One line, naming the input, for the panel and stderr.
std::string failure(const std::string& what, const std::exception& e) {
    const std::string msg = e.what();
    if (dynamic_cast<const std::bad_alloc*>(&e)) return what + ": out of host memory";
    return msg.find(what) != std::string::npos ? msg : what + ": " + msg;
}

constexpr int kThumbnailWidth = 320;  // at most: the panel's content width
const uint8_t kNoBackground[3] = {46, 46, 50};

}  // namespace

void Viewer::open(const std::string& path) {
    const std::string ext = lowerExtension(path);
    if (ext == ".obj" || ext == ".gltf" || ext == ".glb")
        requestScene(path);
    else
        requestMap(path, true);
}

void Viewer::requestMap(const std::string& arg, bool dropped) {
    const uint64_t ticket = ++mapTicket_;
    loading_ = "loading " + arg + ": map, SAT, irradiance reference, " + std::to_string(kMaxLights) + " lights ...";
    const Method method = ui_.method;
    const Split split = ui_.split;
    const app::GlobalOptions g = g_;
    const Refit refit = opt_.refit;
    worker_->post([this, ticket, arg, method, split, g, refit, dropped] {
        try {
            std::shared_ptr<MapData> d;
            if (dropped && !g.projection.empty()) {
                app::GlobalOptions detect = g;
                detect.projection.clear();
                try {
                    d = loadMapData(arg, detect, *lightTables_, refit);
                } catch (const InputError&) {
                    d = loadMapData(arg, g, *lightTables_, refit);
                }
            } else {
                d = loadMapData(arg, g, *lightTables_, refit);
            }
            std::shared_ptr<const Partition> p = d->partition(method, split);
            worker_->toMain([this, ticket, d, p, method, split] {
                if (ticket != mapTicket_) return;  // a newer map was asked for meanwhile
                renderer_->setEnvironment(d->map);
                map_ = d;
                partition_ = p;
                partitionMethod_ = method;
                partitionSplit_ = split;
                ++partitionTicket_;  // partitions requested for the previous map are void
                partitionPending_ = false;
                loading_.clear();
                error_.clear();
                sceneDirty_ = true;
                if (!firstMap_ || opt_.autoExposure) autoEvPending_ = true;
                firstMap_ = false;
                glfwSetWindowTitle(window_->handle(), ("envlight view - " + d->label).c_str());
                std::printf("view: %s: SAT %s; cuts %s\n", d->label.c_str(), d->generator->satHow().c_str(),
                            d->generator->cutsHow().c_str());
                std::fflush(stdout);
                for (const std::string& w : partitionWarnings(*p))
                    std::fprintf(stderr, "envlight: view: %s: %s\n", d->arg.c_str(), w.c_str());
            });
        } catch (const std::exception& e) {
            const std::string msg = failure(arg, e);
            worker_->toMain([this, ticket, msg] {
                if (ticket != mapTicket_) return;
                loading_.clear();
                error_ = msg + (map_ ? " (keeping " + map_->label + ")" : "");
                std::fprintf(stderr, "envlight: view: %s\n", msg.c_str());
                if (!map_ && opt_.frames > 0) scriptFailed_ = true;  // nothing to show: a scripted run fails
            });
        }
    });
}

void Viewer::requestScene(const std::string& path) {
    const uint64_t ticket = ++sceneTicket_;
    loading_ = "loading mesh " + path + " ...";
    worker_->post([this, ticket, path] {
        try {
            auto s = std::make_shared<Scene>(loadScene(path, opt_.sceneOptions));
            worker_->toMain([this, ticket, s] {
                if (ticket != sceneTicket_) return;
                loading_.clear();
                try {
                    renderer_->setScene(*s);  // checks before it replaces anything
                } catch (const std::exception& e) {
                    error_ = failure(s->source, e) + " (keeping " + scene_.source + ")";
                    return;
                }
                scene_ = *s;
                for (const std::string& w : scene_.warnings) std::fprintf(stderr, "envlight: view: %s\n", w.c_str());
                sceneChanged();
                autoEvPending_ = true;  // like a new map: other geometry, other brightness
                error_.clear();
            });
        } catch (const std::exception& e) {
            const std::string msg = failure(path, e);
            worker_->toMain([this, ticket, msg] {
                if (ticket != sceneTicket_) return;
                loading_.clear();
                error_ = msg + " (keeping " + scene_.source + ")";
                std::fprintf(stderr, "envlight: view: %s\n", msg.c_str());
            });
        }
    });
}

void Viewer::sceneChanged() {
    meshBounds_.clear();
    for (const Mesh& m : scene_.meshes) {
        glm::vec3 lo(INFINITY), hi(-INFINITY);
        for (const glm::vec3& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
        if (!m.positions.empty()) meshBounds_.push_back({lo, hi});
    }
    const VkExtent2D e = display_->extent();
    const int w = int(std::max(e.width, 1u)), h = int(std::max(e.height, 1u));
    orbit_ = OrbitCamera::from(defaultCamera(scene_, w, h), scene_);
    // Centre the scene in the part of the window the panel leaves free (when there is room).
    if (w >= 3 * kPanelWidth) orbit_.pan(0.3 * kPanelWidth, 0, h);
    sceneDirty_ = true;
}

void Viewer::requestPartition() {
    if (!map_) return;
    const Method m = ui_.method;
    const Split s = ui_.split;
    if (m == partitionMethod_ && s == partitionSplit_) {
        if (partitionPending_) ++partitionTicket_, partitionPending_ = false, loading_.clear();  // back to the current one
        return;
    }
    if (partitionPending_ && m == pendingMethod_ && s == pendingSplit_) return;
    const uint64_t ticket = ++partitionTicket_;
    partitionPending_ = true;
    pendingMethod_ = m;
    pendingSplit_ = s;
    loading_ = std::string("generating ") + std::to_string(kMaxLights) + " " + methodName(m) + " lights (" +
               splitName(s) + ") ...";
    std::shared_ptr<MapData> d = map_;
    worker_->post([this, ticket, d, m, s] {
        double ms = 0;
        std::shared_ptr<const Partition> p = d->partition(m, s, &ms);
        worker_->toMain([this, ticket, d, p, m, s] {
            if (ticket != partitionTicket_ || d != map_) return;
            partition_ = p;
            partitionMethod_ = m;
            partitionSplit_ = s;
            partitionPending_ = false;
            loading_.clear();
        });
    });
}

void Viewer::requestAnalysis() {
    const uint64_t ticket = ++analysisTicket_;
    std::shared_ptr<MapData> d = map_;
    auto lights = std::make_shared<const std::vector<Light>>(lights_);
    worker_->post([this, ticket, d, lights] {
        // Latest wins: while the slider moves, only the newest set is evaluated.
        if (ticket != analysisTicket_.load()) return;
        const IrradianceError err = d->irradiance->evaluate(*lights);
        PreviewOptions po;
        po.maxWidth = kThumbnailWidth;
        po.markerRadius = 2;
        auto thumb = std::make_shared<const Rgb8Image>(d->thumbnail.draw(d->map, *lights, po));
        worker_->toMain([this, ticket, err, thumb] {
            if (ticket != analysisTicket_.load()) return;
            irradiance_ = err.summary();
            const size_t kIrr = irradiance_.find("irradiance ");
            if (kIrr == 0) irradiance_ = irradiance_.substr(11);
            uint8_t* dst = display_->quads().stage(thumbTexture_, thumb->width, thumb->height);
            for (size_t k = 0; k < size_t(thumb->width) * size_t(thumb->height); ++k) {
                dst[4 * k + 0] = thumb->pixels[3 * k + 0];
                dst[4 * k + 1] = thumb->pixels[3 * k + 1];
                dst[4 * k + 2] = thumb->pixels[3 * k + 2];
                dst[4 * k + 3] = 255;
            }
            analysisShown_ = ticket;
            framesSinceAnalysis_ = 0;
        });
    });
}

void Viewer::makeRenderer() {
    gpu::RasterOptions ro;
    ro.shadowResolution = ui_.shadowResolution;
    ro.softShadows = ui_.soft;
    ro.softConcentrated = opt_.softSun.value_or(ctx_->info.type != VK_PHYSICAL_DEVICE_TYPE_CPU);
    ro.pcssMinShare = opt_.pcssMinShare;
    ro.splitSum = opt_.splitSum;
    ro.incrementalShadows = true;  // slider steps redraw only the changed slots' maps
    ro.maxIncrementalLights = kMaxLights;
    renderer_.reset();  // its shadow maps go first: the new one may need the memory
    renderer_ = std::make_unique<gpu::RasterRenderer>(*ctx_, ro);
    renderer_->setScene(scene_);
    if (map_) renderer_->setEnvironment(map_->map);
    if (!lights_.empty()) renderer_->setLights(lights_);
    appliedShadowRes_ = ui_.shadowResolution;
    appliedSoft_ = ui_.soft;
    sceneDirty_ = true;
}

void Viewer::applyPanel(const PanelActions& a) {
    if (a.open) open(std::string(ui_.openPath.data()));
    if (a.fullResolution) forceFull_ = true;
    if (a.autoExposure) {
        if (hdr_.rgb.width > 0)
            ui_.exposureEv = float(autoExposureEv(hdr_.rgb, hdr_.alpha));
        else
            autoEvPending_ = true;
    }
    if (ui_.shadowResolution != appliedShadowRes_) makeRenderer();
    if (ui_.soft != appliedSoft_) {
        renderer_->setSoftShadows(ui_.soft);
        appliedSoft_ = ui_.soft;
        sceneDirty_ = true;
    }
    requestPartition();
}

void Viewer::updateLights(FrameTiming& t) {
    if (!map_ || !partition_) return;
    const int n = snapCount(ui_.count, partitionSplit_, maxCount(*partition_));
    if (lightsFrom_ == partition_ && n == lightsCount_) return;
    const bool step = lightsFrom_ == partition_;  // same nested sequence: only a few maps change
    const auto t0 = Clock::now();
    std::vector<Light> lights = map_->generator->lightsOf(slotRegions(*partition_, n), LightSetOptions{}.centroid, map_->refit);
    renderer_->setLights(lights);
    t.lightsMs = msSince(t0);
    t.lightsChanged = step;
    lights_ = std::move(lights);
    lightsFrom_ = partition_;
    lightsCount_ = n;
    sceneDirty_ = true;
    if (step) interaction_ = true, lastInteraction_ = Clock::now();
    requestAnalysis();
}

bool Viewer::eyeNearAMesh(const glm::dvec3& eye) const {
    for (const auto& [lo, hi] : meshBounds_) {
        const glm::dvec3 pad = 0.01 * (glm::dvec3(hi) - glm::dvec3(lo)) + 1e-6;
        if (glm::all(glm::greaterThanEqual(eye, glm::dvec3(lo) - pad)) && glm::all(glm::lessThanEqual(eye, glm::dvec3(hi) + pad)))
            return true;
    }
    return false;
}

bool Viewer::setCameraChecked(const OrbitCamera& candidate) {
    const VkExtent2D e = display_->extent();
    const Camera cam = candidate.toCamera(int(e.width), int(e.height));
    // validateCamera casts rays against every closed mesh; only worth it (and only able to
    // fail on "inside a mesh") when the eye is within some mesh's bounds.
    if (eyeNearAMesh(cam.eye)) {
        try {
            validateCamera(cam, scene_);
        } catch (const InputError&) {
            return false;  // the eye would enter an object: stay outside
        }
    }
    orbit_ = candidate;
    sceneDirty_ = true;
    cameraMoved_ = true;
    interaction_ = true;
    lastInteraction_ = Clock::now();
    return true;
}

void Viewer::handleCamera() {
    double x = 0, y = 0;
    glfwGetCursorPos(window_->handle(), &x, &y);
    const double dx = haveCursor_ ? x - lastX_ : 0, dy = haveCursor_ ? y - lastY_ : 0;
    lastX_ = x, lastY_ = y, haveCursor_ = true;
    const double scroll = window_->takeScroll();
    // Over the panel (or while ImGui owns a drag that began there) the mouse is the panel's.
    if (ImGui::GetIO().WantCaptureMouse) return;
    GLFWwindow* w = window_->handle();
    const int h = int(std::max(display_->extent().height, 1u));
    OrbitCamera c = orbit_;
    bool moved = false;
    if (glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS && (dx || dy)) {
        c.rotate(dx, dy, h);
        moved = true;
    } else if (glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS && (dx || dy)) {
        c.pan(dx, dy, h);
        moved = true;
    } else if (glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS && dy) {
        c.dolly(-dy / 50.0);  // 50 pixels up: one wheel step closer
        moved = true;
    }
    if (scroll != 0) {
        c.dolly(scroll);
        moved = true;
    }
    if (moved) setCameraChecked(c);
}

// Shading cost ~ pixels x (lights + 2.5): one light costs about 3.5 lights' worth (geometry,
// background and the light itself), measured on lavapipe; the constant is refitted per frame.
double Viewer::predictMs(int divisor) const {
    const VkExtent2D e = display_->extent();
    const double px = std::ceil(double(e.width) / divisor) * std::ceil(double(e.height) / divisor);
    return msPerPixelLight_ * px * (double(std::max<size_t>(lights_.size(), 1)) + 2.5);
}

int Viewer::chooseDivisor(bool interacting) const {
    if (forceFull_) return 1;
    if (interacting && opt_.interactiveScale > 0) return opt_.interactiveScale;
    if (msPerPixelLight_ <= 0) return 4;  // nothing measured yet: a quick first look
    const double budget = interacting ? opt_.interactiveBudgetMs : opt_.refineBudgetMs;
    for (int d : {1, 2, 3, 4, 6, 8})
        if (predictMs(d) <= budget) return d;
    return 8;
}

void Viewer::renderScene(FrameTiming& t) {
    if (!map_ || lights_.empty()) return;
    const VkExtent2D e = display_->extent();
    // Scripted runs interact in steps (one orbit step or count change per frame); people
    // interact continuously, so a short pause must pass before the view is refined.
    const bool interacting =
        opt_.frames > 0 ? interaction_ : std::chrono::duration<double>(Clock::now() - lastInteraction_).count() < 0.35;
    interaction_ = false;
    auto sizeAt = [&](int div) {
        return std::pair<int, int>(int((e.width + uint32_t(div) - 1) / uint32_t(div)),
                                   int((e.height + uint32_t(div) - 1) / uint32_t(div)));
    };
    if (divisor_ > 0 && sizeAt(divisor_) != std::pair<int, int>(hdr_.rgb.width, hdr_.rgb.height))
        sceneDirty_ = true;  // the window was resized
    int d = divisor_;
    if (sceneDirty_ || divisor_ == 0) {
        d = chooseDivisor(interacting);
        refined_ = !interacting && msPerPixelLight_ > 0;  // a first look (no cost known yet) is refined next
    } else if (forceFull_) {
        forceFull_ = divisor_ != 1;
        if (!forceFull_) return;
        d = 1;
    } else if (!interacting && !refined_) {
        refined_ = true;  // input stopped: refine once, if a finer image fits the budget
        d = chooseDivisor(false);
        if (d >= divisor_) return;
    } else {
        return;
    }
    forceFull_ = false;
    const auto [w, h] = sizeAt(d);
    renderer_->setCamera(orbit_.toCamera(w, h));
    const auto t0 = Clock::now();
    hdr_ = renderer_->render();
    t.renderMs = msSince(t0);
    const gpu::RasterStats& st = renderer_->stats();
    t.shadowMs = st.shadowMs;
    t.shadowMaps = st.shadowMapsDrawn;
    t.shadingMs = st.shadingMs;
    t.rendered = true;
    t.lights = int(lights_.size());
    t.divisor = d;
    t.cameraChanged = cameraMoved_;
    cameraMoved_ = false;
    divisor_ = d;
    sceneDirty_ = false;
    toneDirty_ = true;
    const double perPixel = std::max(t.renderMs - t.shadowMs, 0.0) / (double(w) * h * (double(lights_.size()) + 2.5));
    msPerPixelLight_ = msPerPixelLight_ > 0 ? 0.5 * (msPerPixelLight_ + perPixel) : perPixel;
    if (autoEvPending_) {
        ui_.exposureEv = float(autoExposureEv(hdr_.rgb, hdr_.alpha));
        autoEvPending_ = false;
    }
}

void Viewer::toneMapScene(FrameTiming& t) {
    if (hdr_.rgb.width <= 0) return;
    if (!toneMap_ || toneMap_->exposureEv() != double(ui_.exposureEv) || toneMap_->curve() != ui_.curve) {
        toneMap_.emplace(double(ui_.exposureEv), ui_.curve);
        toneDirty_ = true;
    }
    if (toneBackground_ != ui_.background) toneBackground_ = ui_.background, toneDirty_ = true;
    if (!toneDirty_) return;
    const auto t0 = Clock::now();
    const size_t w = size_t(hdr_.rgb.width);
    uint8_t* dst = display_->quads().stage(sceneTexture_, hdr_.rgb.width, hdr_.rgb.height);
    // Rows on every thread: on a CPU device the frame's host work runs while the device idles.
    parallelRows(hdr_.rgb.height, [&](int y) {
        const size_t at = size_t(y) * w;
        toneMap_->toRgba8(hdr_.rgb.rgb.data() + 3 * at, w, dst + 4 * at);
        if (!ui_.background)
            for (size_t k = at; k < at + w; ++k)
                if (!(hdr_.alpha[k] > 0.5f)) std::copy(kNoBackground, kNoBackground + 3, dst + 4 * k);
    });
    t.tonemapMs = msSince(t0);
    toneDirty_ = false;
}

PanelInfo Viewer::panelInfo() const {
    PanelInfo p;
    if (map_) p.mapLabel = map_->label;
    p.sceneLabel = scene_.source + " (" + std::to_string(scene_.triangleCount()) + " triangles)";
    p.device = ctx_->info.name;
    p.loading = loading_;
    p.error = error_;
    p.notes = renderer_->notes();
    if (p.notes.size() > 2) p.notes.erase(p.notes.begin(), p.notes.end() - 2);
    p.maxCount = partition_ ? maxCount(*partition_) : kMaxLights;
    p.irradiance = irradiance_;
    p.irradianceStale = analysisShown_ != analysisTicket_.load();
    p.thumbnail = thumbTexture_;
    p.timing = lastTiming_;
    p.fps = fps_;
    p.divisor = forceFull_ ? 1 : std::max(divisor_, 1);
    p.fullResolutionMs = msPerPixelLight_ > 0 ? predictMs(1) : 0;
    return p;
}

}  // namespace envlight::view
