// `envlight reference MAP`: the Monte Carlo ground truth (core/reference/reference.h) of the scene the
// raster renderer draws, lit by the whole map; with --lights N, the light set `render` would use
// ray-traced instead (core/reference/light_render.h: exact shadows, no shadow maps), so that the
// raster's error splits into the light set's and the shadow maps'. -o by extension, as `render`: .exr is float RGBA
// whose A channel is the geometry mask (1 where the camera ray hit geometry) that
// `envlight compare --mask geometry` reads; .png is the same image tone-mapped (exposure, ACES
// filmic, sRGB), to look at.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

#include "app/camera_options.h"
#include "app/cli_util.h"
#include "app/commands.h"
#include "app/lightset.h"
#include "core/io/file_read.h"
#include "core/reference/light_render.h"
#include "core/reference/reference.h"

namespace envlight::app {

namespace {

struct ReferenceCliOptions {
    std::string map;
    CameraArgs camera;
    int spp = 64;
    uint64_t seed = 0;
    int threads = 0;
    std::string sampler = "stratified";
    std::string estimator = "mis";
    std::string output;
    std::string exposure = "auto";
    bool quiet = false;
    std::string filter = "box";  // as render's default: the pixel's average, what ground truths give
    // --lights N: the light set (LightSetArgs::count is N), its shape and sampling.
    LightSetArgs set;
    bool lights = false;
    std::string shape = "point";
    int shadowSamples = LightRenderOptions{}.shadowSamples;
    // 4 camera rays per pixel, as many as render's box filter takes: 256 lights at 960x540 stay
    // seconds; more for a cleaner edge.
    int pixelSamples = 4;
};

PixelFilter parseFilter(const std::string& f) { return f == "box" ? PixelFilter::Box : PixelFilter::Centre; }
LightShape parseShape(const std::string& s) {
    return s == "region" ? LightShape::Region : s == "disc" ? LightShape::Disc : LightShape::Point;
}

// A progress line every 5 %: enough to see a 10-minute render move, little enough for a log;
// none in the first second (short renders stay quiet).
std::function<void(double)> progressLines(bool quiet) {
    if (quiet) return {};
    const auto t0 = std::chrono::steady_clock::now();
    return [t0, lastLine = 0](double f) mutable {
        const int pct = int(f * 100);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if ((pct / 5 <= lastLine / 5 && pct < 100) || s < 1.0) return;
        lastLine = pct;
        std::fprintf(stderr, "reference: %3d%%  %.1f s elapsed, ~%.1f s left\n", pct, s, f > 0 ? s / f - s : 0.0);
    };
}

int runReference(const ReferenceCliOptions& o, GlobalOptions& g) {
    // Fail before a long render, not after it.
    checkImageExtension(o.output);
    LightSetOptions lo;
    if (o.lights) try {
            lo = o.set.options();
        } catch (const std::invalid_argument& e) {
            // Here the count is --lights, not render's --count.
            const std::string m = e.what();
            throw std::invalid_argument(m.rfind("--count", 0) == 0 ? "--lights" + m.substr(7) : m);
        }
    double exposureEv = 0;
    const bool autoExposure = !parseExposure(o.exposure, 64, exposureEv);
    checkRenderOutput(o.output, o.map, o.camera.scene);
    const LoadedMap lm = loadMapArg(o.map, g);
    const Scene scene = loadSceneArg(o.camera.scene, o.camera.sceneOptions);
    checkRenderOutput(o.output, o.map, o.camera.scene, &scene);
    const Camera camera = resolveCamera(o.camera, scene);
    const int threads = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    const PixelFilter filter = parseFilter(o.filter);
    ReferenceImage img;
    std::string what, per;
    if (o.lights) {
        // The set `render` draws: the one pipeline on the CLI's tables (app/lightset.h).
        LightGenerator gen(lm.map, parseWeighting(g.weighting), *cliTableBuilder(g));
        const LightSet ls = gen.generate(lo);
        for (const std::string& w : ls.warnings) std::fprintf(stderr, "envlight: %s: %s\n", printable(o.map).c_str(), w.c_str());
        const LightSetRenderer renderer(scene, lm.map);
        LightRenderOptions ro;
        ro.filter = filter;
        ro.pixelSamples = o.pixelSamples;
        ro.shape = parseShape(o.shape);
        ro.shadowSamples = o.shadowSamples;
        ro.seed = o.seed;
        ro.threads = o.threads;
        ro.progress = progressLines(o.quiet);
        img = renderer.render(camera, ls.lights, ro);
        const bool box = filter == PixelFilter::Box, soft = ro.shape != LightShape::Point;
        what = std::to_string(ls.lights.size()) + " lights (" + methodName(lo.method) + ", " + splitName(lo.split) +
               ", refit " + refitName(lo.refit) + ") ray-traced, " + lightShapeName(ro.shape) +
               (soft ? " x " + std::to_string(o.shadowSamples) + " shadow rays" : std::string()) + ", " +
               pixelFilterName(filter) + " filter" + (box ? " x " + std::to_string(o.pixelSamples) : std::string());
    } else {
        const ReferenceRenderer renderer(scene, lm.map);
        ReferenceOptions ro;
        ro.spp = o.spp;
        ro.seed = o.seed;
        ro.threads = o.threads;
        ro.sampler = o.sampler == "independent" ? PixelSampler::Independent : PixelSampler::Stratified;
        ro.estimator = o.estimator == "light" ? Estimator::Light : Estimator::Mis;
        ro.filter = filter;
        ro.progress = progressLines(o.quiet);
        img = renderer.render(camera, ro);
        what = std::to_string(o.spp) + " spp " + o.estimator + " " + o.sampler + ", " + pixelFilterName(filter) + " filter";
        char buf[64];
        std::snprintf(buf, sizeof buf, " (%.4f s per spp)", img.seconds / o.spp);
        per = buf;
    }
    const bool png = lowerExtension(o.output) == ".png";
    exposureEv = writeRenderImage(o.output, img.rgb, img.alpha, autoExposure, exposureEv);
    std::printf("reference: %s, scene %s (%zu triangles), %dx%d, %s, seed %llu, %d threads\n",
                printable(lm.map.source).c_str(), printable(scene.source).c_str(), scene.triangleCount(), camera.width,
                camera.height, what.c_str(), (unsigned long long)o.seed, threads);
    std::printf("reference: %.3f s%s, %.1f M shadow rays (%.2f M/s); wrote %s", img.seconds, per.c_str(),
                img.shadowRays / 1e6, img.shadowRays / 1e6 / std::max(img.seconds, 1e-9), printable(o.output).c_str());
    if (png)
        std::printf(" (exposure %+.2f EV%s, ACES filmic, sRGB; no geometry mask: compare needs the .exr)\n", exposureEv,
                    autoExposure ? " auto" : "");
    else
        std::printf(" (linear RGBA float, A = geometry)\n");
    return kOk;
}

}  // namespace

void addReferenceCommand(CLI::App& app, GlobalOptions& g, int& exitCode) {
    static ReferenceCliOptions o;
    auto* cmd = app.add_subcommand(
        "reference",
        "Monte Carlo ground truth: the render scene lit by the whole map (importance-sampled), exact ray-cast shadows");
    addMapLayoutOptions(cmd, g);
    cmd->add_option("MAP", o.map, "Environment map (.exr, .hdr, .pfm, any layout: --projection), or builtin:sky[:WxH]")->required();
    addSceneCameraOptions(cmd, o.camera);
    auto* spp = cmd->add_option("--spp", o.spp, "Map samples per pixel")->check(CLI::Range(1, 1 << 24))->capture_default_str();
    cmd->add_option("--seed", o.seed, "Random seed (same seed, same image)")->capture_default_str();
    cmd->add_option("--threads", o.threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 1024));
    auto* sampler = cmd->add_option("--sampler", o.sampler, "Per-pixel sample set: stratified or independent")
        ->check(CLI::IsMember({"stratified", "independent"}))
        ->capture_default_str();
    auto* estimator = cmd->add_option("--estimator", o.estimator,
                    "mis: map + BRDF samples, power heuristic (2 shadow rays per sample); light: map samples only")
        ->check(CLI::IsMember({"mis", "light"}))
        ->capture_default_str();
    cmd->add_option("-o,--output", o.output,
                    "Output .exr (linear RGBA, A = geometry mask: what compare reads) or .png (tone-mapped, to look at)")
        ->required();
    cmd->add_option("--exposure", o.exposure, "PNG exposure in EV stops, or auto (log-average of the geometry to 0.18)")
        ->capture_default_str();
    cmd->add_flag("-q,--quiet", o.quiet, "No progress lines on stderr");
    cmd->add_option("--pixel-filter", o.filter,
                    "centre: one camera ray through each pixel centre (the raster's sample position); box: the pixel's "
                    "area average (as other renderers' ground truths): Monte Carlo gives each of its --spp samples its "
                    "own sub-pixel ray, --lights takes --pixel-samples rays")
        ->check(CLI::IsMember({"centre", "box"}))
        ->capture_default_str();
    // --lights N: the light set ray-traced. It takes render's light-set options; N is the count.
    auto* lights = cmd->add_option("--lights", o.set.count,
                                   "Ray-trace the N lights `render` would use (exact shadows) instead of the whole map "
                                   "(dfs: a power of two)");
    lights->excludes(spp)->excludes(sampler)->excludes(estimator);
    addLightSetOptions(cmd, o.set, false, false);
    for (const char* name : {"--method", "--split", "--refit"}) cmd->get_option(name)->needs(lights);
    cmd->add_option("--light-shape", o.shape,
                    "With --lights: point (hard shadows), region (each light's map region, sampled by luminance) or disc "
                    "(a disc of the region's solid angle)")
        ->check(CLI::IsMember({"point", "region", "disc"}))
        ->capture_default_str()
        ->needs(lights);
    cmd->add_option("--shadow-samples", o.shadowSamples, "With --lights and a region or disc shape: shadow rays per light")
        ->check(CLI::Range(1, 1 << 16))
        ->capture_default_str()
        ->needs(lights);
    cmd->add_option("--pixel-samples", o.pixelSamples, "With --lights --pixel-filter box: camera rays per pixel")
        ->check(CLI::Range(1, 1 << 16))
        ->capture_default_str()
        ->needs(lights);
    cmd->callback([&g, &exitCode, lights] {
        o.lights = lights->count() > 0;
        exitCode = runReference(o, g);
    });
}

}  // namespace envlight::app
