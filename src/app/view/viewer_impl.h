// The viewer's state and its two halves: viewer.cpp (set-up, main loop) and viewer_content.cpp
// (maps, meshes, lights, rendering, tone mapping, camera input). The scripted mode is
// script.h's, driven from the main loop.
//
// Threads: the main thread owns GLFW, Dear ImGui and every Vulkan object. The worker
// (worker.h) loads maps and meshes, builds SATs, irradiance references and partitions, and
// evaluates each light set (irradiance error, thumbnail); results come back through
// Worker::drain(). Requests carry a ticket and stale results (a newer request was made) are
// dropped, so the last click wins.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/common.h"
#include "app/view/display.h"
#include "app/view/frame_timing.h"
#include "app/view/map_data.h"
#include "app/view/orbit_camera.h"
#include "app/view/panel.h"
#include "app/view/script.h"
#include "app/view/view_options.h"
#include "app/view/window.h"
#include "app/view/worker.h"
#include "core/scene/scene.h"
#include "core/image/tonemap.h"
#include "core/timing.h"
#include "gpu/raster/raster.h"
#include "gpu/lights/sat_gpu.h"

namespace envlight::view {


class Viewer {
public:
    Viewer(const ViewOptions& options, app::GlobalOptions& g);
    ~Viewer();
    int run();

private:
    // viewer.cpp
    void waitForEvents();
    // The image on screen is of the current settings: map, partition, light count, analysis
    // and thumbnail all arrived and were drawn (what a scripted frame waits for).
    bool settled() const;
    void printLayoutOnce();

    // viewer_content.cpp
    void open(const std::string& path);
    // `dropped`: a file dropped on the window (or --open), whose layout is detected; the command
    // line's --projection describes its own map, and is used for a dropped one only where
    // detection cannot tell (a square).
    void requestMap(const std::string& arg, bool dropped = false);
    void requestScene(const std::string& path);
    void requestPartition();
    void requestAnalysis();
    void applyPanel(const PanelActions& actions);
    void updateLights(FrameTiming& t);
    void handleCamera();
    bool setCameraChecked(const OrbitCamera& candidate);
    void renderScene(FrameTiming& t);
    int chooseDivisor(bool interacting) const;
    double predictMs(int divisor) const;
    void toneMapScene(FrameTiming& t);
    void makeRenderer();
    void sceneChanged();
    PanelInfo panelInfo() const;
    bool eyeNearAMesh(const glm::dvec3& eye) const;

    ViewOptions opt_;
    app::GlobalOptions& g_;

    // Declaration order is destruction order in reverse: the worker (last) stops first, then
    // the renderer and display go before the context, and the window outlives its surface.
    std::unique_ptr<Window> window_;
    std::unique_ptr<gpu::Context> ctx_;
    // The worker's own logical device on the same GPU and instance (gpu::createDeviceContext),
    // for SATs and cuts (none on a CPU device, where the CPU path is faster): the two threads
    // never share a queue or a command pool. After ctx_ (destroyed first), before map_, whose
    // tables live on it.
    std::unique_ptr<gpu::Context> workerCtx_;
    std::unique_ptr<gpu::GpuSatBuilder> workerSat_;
    std::unique_ptr<TableBuilder> lightTables_;  // the worker's: on workerCtx_, or the CPU's
    std::unique_ptr<Display> display_;
    std::unique_ptr<gpu::RasterRenderer> renderer_;
    int sceneTexture_ = -1, thumbTexture_ = -1;

    // What is shown
    PanelState ui_;
    PanelLayout layout_;
    std::shared_ptr<MapData> map_;
    std::shared_ptr<const Partition> partition_;
    Method partitionMethod_ = Method::Variance;
    Split partitionSplit_ = Split::Greedy;
    Scene scene_;
    std::vector<std::pair<glm::vec3, glm::vec3>> meshBounds_;  // where validateCamera must look
    OrbitCamera orbit_;
    std::vector<Light> lights_;
    std::shared_ptr<const Partition> lightsFrom_;  // the partition the current lights came from
    int lightsCount_ = 0;
    bool partitionPending_ = false;
    Method pendingMethod_ = Method::Variance;
    Split pendingSplit_ = Split::Greedy;
    bool firstMap_ = true;
    bool cameraMoved_ = false;
    bool interaction_ = false;           // the camera or the light count changed this frame
    Clock::time_point lastInteraction_ = Clock::now() - std::chrono::hours(1);
    int divisor_ = 0;                    // of the image in hdr_ (0: none yet)
    bool refined_ = false;               // hdr_ is the idle refinement of the current view
    bool forceFull_ = false;             // the next render is at full resolution
    double msPerPixelLight_ = 0;         // cost model of the shading pass, from the last render
    int appliedShadowRes_ = -1;
    bool appliedSoft_ = true;

    // Worker requests: the ticket of the newest of each kind; older results are dropped.
    uint64_t mapTicket_ = 0, sceneTicket_ = 0, partitionTicket_ = 0;
    std::atomic<uint64_t> analysisTicket_{0};
    uint64_t analysisShown_ = 0;  // ticket of the analysis on screen
    int framesSinceAnalysis_ = 0; // presented frames since it arrived (ImGui sizes windows a frame late)
    std::string loading_;
    std::string error_;
    std::string irradiance_;

    // The last rendered frame (linear HDR) and its display bytes.
    gpu::RasterImage hdr_;
    bool sceneDirty_ = true, toneDirty_ = true, autoEvPending_ = true;
    std::optional<DisplayToneMap> toneMap_;
    bool toneBackground_ = true;
    FrameTiming lastTiming_;
    double fps_ = 0;
    Clock::time_point lastFrame_ = Clock::now();

    // Input
    double lastX_ = 0, lastY_ = 0;
    bool haveCursor_ = false;

    // Scripted mode
    Script script_{opt_};
    bool layoutPrinted_ = false;
    int frameNumber_ = 0;
    bool scriptFailed_ = false;  // the scripted run cannot go on (the first map failed)

    std::unique_ptr<Worker> worker_;
};

}  // namespace envlight::view
