// `envlight render MAP`: the scene lit by the map's N directional lights, rasterised with one
// shadow map per light (gpu/raster/raster.h). Output by extension: .exr (linear RGBA float, A = geometry
// mask, as `envlight reference` writes, so `envlight compare --mask geometry` works on it) or
// .png (exposure, ACES filmic, sRGB). Both go through core/io/output_file.h; nothing is written
// on error, and an output that is one of the inputs is refused before the work starts.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "app/camera_options.h"
#include "app/cli_util.h"
#include "app/commands.h"
#include "app/lightset.h"
#include "core/io/file_read.h"
#include "core/timing.h"
#include "gpu/raster/raster.h"
#include "gpu/vk/vk_check.h"

namespace envlight::app {

namespace {

struct RenderCliOptions {
    std::string map;
    LightSetArgs set;
    CameraArgs camera;
    int shadowRes = 0;
    bool soft = false, hard = false, noSoftSun = false;
    std::string exposure = "auto";
    int msaa = 1;
    // Box by default: against a box-filtered ground truth it halves the error of pixel centres on
    // real maps, for about 1.2-1.35x the whole render (docs/benchmarks.md#pixel-filter).
    PixelFilter pixelFilter = PixelFilter::Box;
    int tapBudget = 0;
    double pcssMinShare = kDefaultPcssMinShare;
    std::string specular = "split-sum";
    std::string output;
};

// 0.002 -> "0.2 %".
std::string formatShare(double share) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g %%", share * 100.0);
    return buf;
}

int runRender(const RenderCliOptions& o, GlobalOptions& g) {
    // Everything that can be checked cheaply is checked before the work starts.
    checkImageExtension(o.output);
    const LightSetOptions lo = o.set.options();
    double exposureEv = 0;
    const bool autoExposure = !parseExposure(o.exposure, 64, exposureEv);
    checkRenderOutput(o.output, o.map, o.camera.scene);
    const LoadedMap lm = loadMapArg(o.map, g);
    const Scene scene = loadSceneArg(o.camera.scene, o.camera.sceneOptions);
    for (const std::string& w : scene.warnings) std::fprintf(stderr, "envlight: %s\n", w.c_str());
    // The files the scene referred to (materials, buffers, textures) are inputs too.
    checkRenderOutput(o.output, o.map, o.camera.scene, &scene);
    const Camera camera = resolveCamera(o.camera, scene);

    // Lights: the one pipeline (core/lights/light_set.h) on the CLI's tables (app/lightset.h).
    const auto t0 = Clock::now();
    LightGenerator gen(lm.map, parseWeighting(g.weighting), *cliTableBuilder(g));
    const LightSet ls = gen.generate(lo);
    const double lightsMs = msSince(t0);
    for (const std::string& w : ls.warnings) std::fprintf(stderr, "envlight: %s: %s\n", printable(o.map).c_str(), w.c_str());

    gpu::RasterOptions ro;
    ro.shadowResolution = o.shadowRes;
    // Soft shadows by default on GPUs, hard on CPU devices such as lavapipe, as in the viewer:
    // there PCSS costs several times the hard pass for a modestly lower error, so at equal error
    // Monte Carlo catches up (bench render: speedup = MC time at the raster's error / raster time).
    ro.softShadows = o.soft || (!o.hard && context(g).info.type != VK_PHYSICAL_DEVICE_TYPE_CPU);
    ro.softConcentrated = !o.noSoftSun;
    ro.samples = o.msaa;
    ro.pixelFilter = o.pixelFilter;
    ro.tapBudget = o.tapBudget;
    ro.pcssMinShare = o.pcssMinShare;
    ro.splitSum = o.specular == "split-sum";
    gpu::RasterRenderer renderer(context(g), ro);
    renderer.setScene(scene);
    renderer.setEnvironment(lm.map);
    renderer.setLights(ls.lights);
    renderer.setCamera(camera);
    const auto t1 = Clock::now();
    const gpu::RasterImage img = renderer.render();
    const double renderMs = msSince(t1);
    for (const std::string& n : renderer.notes()) std::fprintf(stderr, "envlight: note: %s\n", n.c_str());

    const gpu::RasterStats& st = renderer.stats();
    const bool png = lowerExtension(o.output) == ".png";
    exposureEv = writeRenderImage(o.output, img.rgb, img.alpha, autoExposure, exposureEv);

    std::printf("render: %s %dx%d, scene %s (%zu triangles), %dx%d, %zu lights (%s, %s)\n", printable(lm.map.source).c_str(),
                lm.map.width, lm.map.height, printable(scene.source).c_str(), scene.triangleCount(), camera.width, camera.height,
                ls.lights.size(), methodName(lo.method), splitName(lo.split));
    std::printf("render: lights %.1f ms (SAT %s %.1f ms, cuts %s %.1f ms, lights %.2f ms)\n", lightsMs,
                gen.satHow().c_str(), gen.satMs(), gen.cutsHow().c_str(), ls.cutsMs, ls.lightsMs);
    const std::string sunMaps = st.sunResolution ? " + " + std::to_string(st.sunMapsDrawn) + " sun maps " +
                                                       std::to_string(st.sunResolution) + "x" + std::to_string(st.sunResolution)
                                                 : std::string();
    const std::string filter = o.pixelFilter == PixelFilter::Box
                                   ? "; box pixel filter, " + std::to_string(st.supersample * st.supersample) +
                                         " pixel centres per pixel" +
                                         (st.samples > 1 ? ", " + std::to_string(st.samples) + "x MSAA" : std::string())
                               : o.msaa > 1 ? "; " + std::to_string(o.msaa) + "x MSAA" : std::string();
    std::printf("render: shadow pass %.1f ms (%zu maps %dx%d%s, %.0f MiB), shading pass %.1f ms (%s%s), wall %.1f ms\n",
                st.shadowMs, size_t(st.shadowMaps), st.shadowResolution, st.shadowResolution, sunMaps.c_str(),
                st.shadowBytes / 1048576.0, st.shadingMs,
                st.soft ? ("soft: " + std::to_string(st.blockerTaps) + " blocker + " + std::to_string(st.filterTaps) +
                           " filter taps per shadow map" +
                           (st.oneTapMaps ? ", one 2x2 PCF tap for the " + std::to_string(st.oneTapMaps) + " under " +
                                                formatShare(o.pcssMinShare) + " of the light"
                                          : std::string()))
                              .c_str()
                        : st.concentratedSoftMaps
                        ? ("hard: one 2x2 PCF tap per shadow map, PCSS for the " + std::to_string(st.concentratedSoftMaps) +
                           " of the map's concentrated part").c_str()
                        : "hard: one 2x2 PCF tap per shadow map",
                filter.c_str(), renderMs);
    if (png)
        std::printf("render: wrote %s (exposure %+.2f EV%s, ACES filmic, sRGB)\n", printable(o.output).c_str(), exposureEv,
                    autoExposure ? " auto" : "");
    else
        std::printf("render: wrote %s (linear RGBA float, A = geometry)\n", printable(o.output).c_str());
    return kOk;
}

}  // namespace

int runRenderDefaults(const std::string& map, const std::string& output, GlobalOptions& g) {
    RenderCliOptions o;
    o.map = map;
    o.output = output;
    return runRender(o, g);
}

void addRenderCommand(CLI::App& app, GlobalOptions& g, int& exitCode) {
    static RenderCliOptions o;
    auto* cmd = app.add_subcommand("render", "Render a scene lit by the map's N directional lights, with shadow maps");
    addMapLayoutOptions(cmd, g);
    cmd->add_option("MAP", o.map, "Environment map (.exr, .hdr, .pfm, any layout: --projection), or builtin:sky[:WxH]")->required();
    addLightSetOptions(cmd, o.set, true, false);
    addSceneCameraOptions(cmd, o.camera);
    cmd->add_option("--shadow-res", o.shadowRes, "Shadow map resolution (default: 1024 up to 64 lights, then ~64 M texels in all)")
        ->check(CLI::Range(16, 16384));
    auto* soft = cmd->add_flag("--soft", o.soft, "Soft shadows sized by each light's region (default on GPUs)");
    cmd->add_flag("--hard", o.hard,
                  "Hard shadows: one 2x2 PCF tap per shadow map, but PCSS for the sun's (default on CPU devices)")
        ->excludes(soft);
    addNoSoftSunOption(cmd, o.noSoftSun);
    cmd->add_option("--exposure", o.exposure, "PNG exposure in EV stops, or auto (log-average of the geometry to 0.18)")
        ->capture_default_str();
    cmd->add_option("--msaa", o.msaa,
                    "MSAA samples per pixel: 1 or 4 (coverage per sample, shading once per pixel; with --pixel-filter box, "
                    "per each of its 2x2 pixel centres)")
        ->check(CLI::IsMember({1, 4}))
        ->capture_default_str();
    addPixelFilterOption(cmd, o.pixelFilter);
    cmd->add_option("--tap-budget", o.tapBudget, "Soft-shadow taps per pixel over all lights (default 1024)")
        ->check(CLI::Range(1, 1 << 20));
    addPcssMinShareOption(cmd, o.pcssMinShare);
    addSpecularOption(cmd, o.specular);
    cmd->add_option("-o,--output", o.output, "Output .exr (linear RGBA) or .png (tone-mapped)")->required();
    cmd->callback([&g, &exitCode] { exitCode = runRender(o, g); });
}

}  // namespace envlight::app
