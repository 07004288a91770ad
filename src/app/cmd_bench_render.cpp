// `envlight bench render`: the report's table (section III: render time per method and light
// count) redone with errors. For each scene: a converged Monte Carlo reference; then for every
// N of --counts the raster renderer with median-cut and variance-minimisation lights (shadow and
// shading passes timed apart) and the Monte Carlo renderer with N samples per pixel (the
// report's "PBRT Default" column), each with its relRMSE against the reference on the geometry
// pixels, and again with the reference's brightest 0.1 % of those pixels left out (one glint
// cannot decide). Per raster row and per metric: the time Monte Carlo needs to reach that row's
// error, over the raster's time (the speedup).
//
// Monte Carlo's time at a given error: renders at 1, 2, 4, ... spp (a ladder, shared by every
// row, stopped once it is below every row's error or at --ref-spp, where the reference's own
// noise would be measured), then between the two rungs that bracket the target error,
// log(error) is interpolated linearly in log(spp) (the error of an unbiased estimator falls as
// spp^-k, k = 1/2 for independent samples, a little more for stratified ones, so over one
// doubling a power law fits) and the time linearly in spp (each sample costs the same).
//
// The report's own rows (its Table: pbrt's distant lights with ray-traced shadows): each light set
// also ray-traced with exact shadows (core/reference/light_render.h), its time and error, and
// Monte Carlo's time to reach that error. Each raster row's error is then split in two: the light
// set's own (ray-traced against the reference) and the shadow maps' (raster against ray-traced).
// The ray-traced lights' shadows match the raster's: point lights for hard shadows, each light's
// region for soft ones (--traced-shape), with the raster's pixel filter.
//
// Outputs in --out-dir: bench_render.md (tables), bench_render.csv (one row per render), both
// made by bench_render_report.cpp; contact_<scene>.png (rows median / variance / Monte Carlo,
// columns N, last column the reference; one exposure for the whole sheet) and
// reference_<scene>.exr.
//
// Timing: raster times are the minimum over --repeat renders (GPU timestamps for the passes,
// wall for the whole render() including the read-back); each repeat re-uploads the lights so
// the shadow pass runs every time, and renders every --specular setting in turn. Monte Carlo
// times are the wall time of one render. Both run on the same CPU cores when the Vulkan device
// is lavapipe.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <tuple>

#include "app/bench_render_report.h"
#include "app/camera_options.h"
#include "app/cli_util.h"
#include "app/commands.h"
#include "app/lightset.h"
#include "core/io/file_read.h"
#include "core/image/contact_sheet.h"
#include "core/image/image_compare.h"
#include "core/io/image_io.h"
#include "core/io/output_file.h"
#include "core/timing.h"
#include "core/reference/light_render.h"
#include "core/reference/reference.h"
#include "gpu/raster/raster.h"

namespace envlight::app {

namespace {

namespace fs = std::filesystem;
using namespace bench_render;

struct BenchRenderOptions {
    std::string map = "builtin:sky";
    std::vector<std::string> scenes{"builtin:default", "builtin:bench"};
    std::vector<int> counts{4, 16, 64, 256};
    std::string size = "480x270";
    int refSpp = 1024;
    int repeat = 3;
    int maxSpp = 1 << 16;
    std::string estimator = "mis";
    std::string refit = refitName(LightSetOptions{}.refit);
    std::string outDir = "bench_render";
    bool noSearch = false;
    bool soft = false, hard = false;  // neither: the renderer's default for the device (cmd_render.cpp)
    bool noSoftSun = false;
    double pcssMinShare = kDefaultPcssMinShare;
    int shadowRes = 0;                // 0: the renderer's (autoShadowResolution)
    std::string specular = "both";    // split-sum, lights or both (rows for each)
    bool noTraced = false;            // no ray-traced rows (and no split)
    std::string tracedShape = "auto";  // point, region, disc; auto: region for soft raster shadows, else point
    PixelFilter pixelFilter = PixelFilter::Centre;  // every renderer's: raster, ray-traced and Monte Carlo
};

LightShape tracedShape(const BenchRenderOptions& o, bool softRaster) {
    if (o.tracedShape == "region") return LightShape::Region;
    if (o.tracedShape == "disc") return LightShape::Disc;
    if (o.tracedShape == "point") return LightShape::Point;
    return softRaster ? LightShape::Region : LightShape::Point;
}

std::vector<std::string> specularModes(const BenchRenderOptions& o) {
    if (o.specular == "both") return {"split-sum", "lights"};
    return {o.specular};
}

constexpr double kTrimFraction = 0.001;

std::string sceneLabel(const std::string& s) {
    if (s.empty() || s == "builtin:default") return "default";
    if (s == "builtin:bench") return "bench_scene";
    return fs::path(s).stem().string();
}

std::vector<uint8_t> maskOf(const std::vector<float>& alpha) {
    std::vector<uint8_t> m(alpha.size());
    for (size_t i = 0; i < alpha.size(); ++i) m[i] = alpha[i] > 0.5f;
    return m;
}

std::string referencePath(const BenchRenderOptions& o, const std::string& label) {
    return (fs::path(o.outDir) / ("reference_" + label + ".exr")).string();
}
std::string contactPath(const BenchRenderOptions& o, const std::string& label) {
    return (fs::path(o.outDir) / ("contact_" + label + ".png")).string();
}
std::string csvPath(const BenchRenderOptions& o) { return (fs::path(o.outDir) / "bench_render.csv").string(); }
std::string mdPath(const BenchRenderOptions& o) { return (fs::path(o.outDir) / "bench_render.md").string(); }

class BenchScene {
public:
    BenchScene(const BenchRenderOptions& o, const std::string& sceneArg, const LoadedMap& lm, LightGenerator& gen)
        : o_(o), label_(sceneLabel(sceneArg)), map_(lm.map), gen_(gen), scene_(loadSceneArg(sceneArg)) {
        CameraArgs ca;
        ca.size = o.size;
        camera_ = resolveCamera(ca, scene_);
        mc_ = std::make_unique<ReferenceRenderer>(scene_, map_);
        if (!o.noTraced) traced_ = std::make_unique<LightSetRenderer>(scene_, map_);
        estimator_ = o.estimator == "light" ? Estimator::Light : Estimator::Mis;
    }

    // Reference as the mean of two independent halves A, B; its own noise is estimated as
    // relRMSE(A, B) / 2: Var(A - B) = 2 s^2 / (R/2) = 4 s^2 / R = 4 Var((A + B) / 2).
    void renderReference() {
        ReferenceOptions ro;
        ro.spp = std::max(1, o_.refSpp / 2);
        ro.estimator = estimator_;
        ro.filter = o_.pixelFilter;
        ro.seed = 1'000'001;
        std::fprintf(stderr, "bench render: %s: reference, 2 x %d spp...\n", label_.c_str(), ro.spp);
        const ReferenceImage a = mc_->render(camera_, ro);
        ro.seed = 1'000'002;
        const ReferenceImage b = mc_->render(camera_, ro);
        refMs_ = (a.seconds + b.seconds) * 1e3;
        ref_ = a;
        for (size_t i = 0; i < ref_.rgb.rgb.size(); ++i) ref_.rgb.rgb[i] = 0.5f * (a.rgb.rgb[i] + b.rgb.rgb[i]);
        mask_ = maskOf(ref_.alpha);
        maskTrim_ = withoutBrightestPixels(ref_.rgb, mask_, kTrimFraction);
        refNoise_ = compareImages(a.rgb, b.rgb, mask_).relRmse / 2;
        writeExr(referencePath(o_, label_), ref_.rgb, ref_.alpha);
        std::fprintf(stderr, "bench render: %s: reference %.1f s, estimated own relRMSE %.4g\n", label_.c_str(),
                     refMs_ / 1e3, refNoise_);
    }

    // Per light set, the specular settings' renders alternate within each repeat, so that a
    // change in the machine's load hits both alike (their ratio is what the table compares).
    void renderRaster(gpu::RasterRenderer& r, const LightRenderOptions& tracedOptions) {
        r.setScene(scene_);
        r.setEnvironment(map_);
        r.setCamera(camera_);
        const std::vector<std::string> modes = specularModes(o_);
        std::vector<std::vector<Row>> byMode(modes.size());
        for (Method m : {Method::MedianCut, Method::Variance}) {
            for (int n : o_.counts) {
                LightSetOptions lo;
                lo.method = m;
                lo.count = n;
                lo.refit = *parseRefit(o_.refit);
                const LightSet ls = gen_.generate(lo);
                for (const std::string& w : ls.warnings) std::fprintf(stderr, "envlight: bench render: %s\n", w.c_str());
                std::vector<Row> row(modes.size());
                std::vector<gpu::RasterImage> img(modes.size());
                for (size_t j = 0; j < modes.size(); ++j) {
                    row[j].scene = label_;
                    row[j].kind = m == Method::MedianCut ? RowKind::MedianCut : RowKind::Variance;
                    row[j].specular = modes[j];
                    row[j].n = int(ls.lights.size());
                    row[j].lightsMs = ls.cutsMs + ls.lightsMs;
                    row[j].shadowMs = row[j].shadingMs = row[j].renderMs = std::numeric_limits<double>::infinity();
                }
                for (int k = 0; k < o_.repeat; ++k)
                    for (size_t j = 0; j < modes.size(); ++j) {
                        r.setSplitSum(modes[j] == "split-sum");
                        r.setLights(ls.lights);  // stale shadow maps: the shadow pass runs every repeat
                        const auto t0 = Clock::now();
                        img[j] = r.render();
                        row[j].renderMs = std::min(row[j].renderMs, msSince(t0));
                        row[j].shadowMs = std::min(row[j].shadowMs, r.stats().shadowMs);
                        row[j].shadingMs = std::min(row[j].shadingMs, r.stats().shadingMs);
                        row[j].shadowRes = r.stats().shadowResolution;
                    }
                Row tracedRow;
                EnvMap tracedImage;
                if (traced_) {
                    tracedRow = row[0];
                    tracedRow.traced = true;
                    tracedRow.specular = "lights";
                    tracedRow.shadowMs = tracedRow.shadingMs = 0;
                    const ReferenceImage t = traced_->render(camera_, ls.lights, tracedOptions);
                    tracedRow.renderMs = t.seconds * 1e3;
                    tracedRow.err = compareImages(ref_.rgb, t.rgb, mask_);
                    tracedRow.errTrim = compareImages(ref_.rgb, t.rgb, maskTrim_);
                    std::fprintf(stderr, "bench render: %s: %s %d lights ray-traced: %.1f ms, relRMSE %.4f (%.4f trimmed)\n",
                                 label_.c_str(), rowKindName(tracedRow.kind), tracedRow.n, tracedRow.renderMs,
                                 tracedRow.err.relRmse, tracedRow.errTrim.relRmse);
                    tracedImage = t.rgb;
                }
                for (size_t j = 0; j < modes.size(); ++j) {
                    if (traced_) {
                        row[j].split = true;
                        row[j].lightSetErr = tracedRow.err;
                        row[j].shadowErr = compareImages(tracedImage, img[j].rgb, withTestCoverage(mask_, img[j].alpha));
                    }
                    // Over the pixels both renders cover (image_compare.h withTestCoverage: a
                    // coverage tie compares floor with background, not the lighting).
                    row[j].err = compareImages(ref_.rgb, img[j].rgb, withTestCoverage(mask_, img[j].alpha, &row[j].uncovered));
                    row[j].errTrim = compareImages(ref_.rgb, img[j].rgb, withTestCoverage(maskTrim_, img[j].alpha));
                    std::fprintf(stderr, "bench render: %s: %s %d lights (%s specular): %.1f ms, relRMSE %.4f (%.4f trimmed)\n",
                                 label_.c_str(), rowKindName(row[j].kind), row[j].n, modes[j].c_str(), row[j].renderMs,
                                 row[j].err.relRmse, row[j].errTrim.relRmse);
                    byMode[j].push_back(row[j]);
                    tiles_[{row[j].kind, modes[j], n}] = std::move(img[j].rgb);
                }
                if (traced_) {
                    tracedRows.push_back(tracedRow);
                    tiles_[{tracedRow.kind, kTracedTile, n}] = std::move(tracedImage);
                }
            }
        }
        for (const std::vector<Row>& b : byMode) rows.insert(rows.end(), b.begin(), b.end());
        rows.insert(rows.end(), tracedRows.begin(), tracedRows.end());
    }

    // One Monte Carlo render at spp (cached): its metrics and wall time.
    struct McResult {
        ImageMetrics err, errTrim;
        double ms = 0;
    };
    const McResult& mcAt(int spp, bool keepImage = false, int n = 0) {
        auto it = mcCache_.find(spp);
        if (it != mcCache_.end() && !keepImage) return it->second;
        ReferenceOptions ro;
        ro.spp = spp;
        ro.estimator = estimator_;
        ro.filter = o_.pixelFilter;
        ro.seed = 77 + uint64_t(spp);  // never the reference's seeds
        const ReferenceImage img = mc_->render(camera_, ro);
        mcCache_[spp] = {compareImages(ref_.rgb, img.rgb, mask_), compareImages(ref_.rgb, img.rgb, maskTrim_),
                         img.seconds * 1e3};
        if (keepImage) tiles_[{RowKind::MonteCarlo, "", n}] = img.rgb;
        return mcCache_[spp];
    }

    void renderMonteCarlo() {
        for (int n : o_.counts) {
            const McResult& mc = mcAt(n, true, n);
            Row row;
            row.scene = label_;
            row.kind = RowKind::MonteCarlo;
            row.n = n;
            row.renderMs = mc.ms;
            row.err = mc.err;
            row.errTrim = mc.errTrim;
            std::fprintf(stderr, "bench render: %s: Monte Carlo %d spp: %.1f ms, relRMSE %.4f (%.4f trimmed)\n",
                         label_.c_str(), n, mc.ms, mc.err.relRmse, mc.errTrim.relRmse);
            rows.push_back(row);
        }
    }

    // The ladder 1, 2, 4, ... spp up to the cap, stopped once below every raster row's error
    // on both metrics; then each row's Match by interpolation between the bracketing rungs.
    void search() {
        const int cap = std::min(o_.maxSpp, o_.refSpp);
        double minErr = INFINITY, minTrim = INFINITY;
        for (const Row& r : rows)
            if (r.lightSet()) minErr = std::min(minErr, r.err.relRmse), minTrim = std::min(minTrim, r.errTrim.relRmse);
        std::vector<Rung> ladder, ladderTrim;
        for (int spp = 1;; spp = std::min(2 * spp, cap)) {
            const McResult& m = mcAt(spp);
            ladder.push_back({spp, m.err.relRmse, m.ms});
            ladderTrim.push_back({spp, m.errTrim.relRmse, m.ms});
            if ((m.err.relRmse <= minErr && m.errTrim.relRmse <= minTrim) || spp >= cap) break;
        }
        for (Row& r : rows) {
            if (!r.lightSet()) continue;
            r.match = matchOf(ladder, r.err.relRmse);
            r.matchTrim = matchOf(ladderTrim, r.errTrim.relRmse);
            std::fprintf(stderr, "bench render: %s: %s-%d (%s): Monte Carlo reaches relRMSE %.4f at %.0f spp (%.2fx), "
                         "trimmed %.4f at %.0f spp (%.2fx)\n", label_.c_str(), rowKindName(r.kind), r.n, r.traced ? "ray-traced" : r.specular.c_str(), r.err.relRmse,
                         r.match.spp, r.speedup(), r.errTrim.relRmse, r.matchTrim.spp, r.speedupTrim());
        }
    }

    void writeContactSheet() const {
        std::vector<std::vector<const EnvMap*>> grid;
        std::vector<std::pair<RowKind, std::string>> kinds;  // with the specular setting
        for (const std::string& spec : specularModes(o_))
            for (RowKind kind : {RowKind::MedianCut, RowKind::Variance}) kinds.push_back({kind, spec});
        if (traced_)
            for (RowKind kind : {RowKind::MedianCut, RowKind::Variance}) kinds.push_back({kind, kTracedTile});
        kinds.push_back({RowKind::MonteCarlo, ""});
        for (const auto& [kind, spec] : kinds) {
            std::vector<const EnvMap*> row;
            for (int n : o_.counts) {
                auto it = tiles_.find({kind, spec, n});
                row.push_back(it == tiles_.end() ? nullptr : &it->second);
            }
            row.push_back(grid.empty() ? &ref_.rgb : nullptr);
            grid.push_back(row);
        }
        const double exposure = autoExposure(ref_.rgb);
        writePng(contactPath(o_, label_), contactSheet(grid, exposure));
    }

    const std::string& label() const { return label_; }
    const Camera& camera() const { return camera_; }
    const Scene& scene() const { return scene_; }
    double refMs() const { return refMs_; }
    double refNoise() const { return refNoise_; }

    std::vector<Row> rows;

private:
    static constexpr const char* kTracedTile = "ray-traced";  // the tiles' key in place of a specular setting
    std::vector<Row> tracedRows;
    std::unique_ptr<LightSetRenderer> traced_;
    const BenchRenderOptions& o_;
    std::string label_;
    const EnvMap& map_;
    LightGenerator& gen_;
    Scene scene_;
    Camera camera_;
    Estimator estimator_ = Estimator::Mis;
    std::unique_ptr<ReferenceRenderer> mc_;
    ReferenceImage ref_;
    std::vector<uint8_t> mask_, maskTrim_;
    double refMs_ = 0, refNoise_ = 0;
    std::map<int, McResult> mcCache_;
    std::map<std::tuple<RowKind, std::string, int>, EnvMap> tiles_;  // kind, specular ("" for Monte Carlo), N
};

int runBenchRender(const BenchRenderOptions& o, GlobalOptions& g) {
    for (int n : o.counts) checkLightCount(n, Split::Greedy);
    if (o.counts.empty()) throw std::invalid_argument("--counts: at least one count");
    int w, h;
    parseSize(o.size, w, h);
    std::error_code ec;
    fs::create_directories(o.outDir, ec);
    if (!fs::is_directory(o.outDir)) throw InputError(o.outDir + ": cannot create the output folder");
    const LoadedMap lm = loadMapArg(o.map, g);
    LightGenerator gen(lm.map, parseWeighting(g.weighting), *cliTableBuilder(g));
    gpu::RasterOptions ro;
    ro.softShadows = o.soft || (!o.hard && context(g).info.type != VK_PHYSICAL_DEVICE_TYPE_CPU);
    ro.softConcentrated = !o.noSoftSun;
    ro.pcssMinShare = o.pcssMinShare;
    ro.shadowResolution = o.shadowRes;
    ro.pixelFilter = o.pixelFilter;
    gpu::RasterRenderer raster(context(g), ro);
    const std::string device = context(g).info.name;

    // Every scene is loaded and every output checked before the first (minutes-long) render.
    std::vector<std::unique_ptr<BenchScene>> scenes;
    std::vector<std::string> inputs{o.map}, outputs{csvPath(o), mdPath(o)};
    for (const std::string& s : o.scenes) {
        scenes.push_back(std::make_unique<BenchScene>(o, s, lm, gen));
        for (const std::string& in : sceneInputs(s, &scenes.back()->scene())) inputs.push_back(in);
        outputs.push_back(referencePath(o, scenes.back()->label()));
        outputs.push_back(contactPath(o, scenes.back()->label()));
    }
    checkOutputs(outputs, inputs);
    LightRenderOptions tracedOptions;
    tracedOptions.shape = tracedShape(o, ro.softShadows);
    tracedOptions.filter = o.pixelFilter;
    for (const auto& b : scenes) {
        b->renderReference();
        b->renderRaster(raster, tracedOptions);
        b->renderMonteCarlo();
        if (!o.noSearch) b->search();
        b->writeContactSheet();
    }

    std::vector<SceneReport> reports;
    for (const auto& s : scenes) reports.push_back({s->label(), s->scene().triangleCount(), s->refMs(), s->refNoise(), s->rows});
    writeOutputFile(csvPath(o), csvReport(reports));

    ReportSetup setup;
    setup.mapSource = lm.map.source;
    setup.mapWidth = lm.map.width;
    setup.mapHeight = lm.map.height;
    setup.width = w;
    setup.height = h;
    setup.device = device;
    setup.softShadows = ro.softShadows;
    setup.repeat = o.repeat;
    setup.estimator = estimatorName(o.estimator == "light" ? Estimator::Light : Estimator::Mis);
    setup.refSpp = o.refSpp;
    setup.satMs = gen.satMs();
    setup.satHow = gen.satHow();
    setup.cutsHow = gen.cutsHow();
    setup.noSearch = o.noSearch;
    setup.specular = o.specular;
    setup.specularModes = specularModes(o);
    setup.counts = o.counts;
    setup.pixelFilter = pixelFilterName(o.pixelFilter);
    setup.traced = !o.noTraced;
    setup.tracedHow = std::string(lightShapeName(tracedOptions.shape)) + " lights, " + pixelFilterName(tracedOptions.filter) +
                      " pixel filter";
    const std::string md = markdownReport(setup, reports);
    writeOutputFile(mdPath(o), md);
    std::printf("%s", md.c_str());
    std::printf("wrote %s/bench_render.md, bench_render.csv, contact_*.png, reference_*.exr\n", printable(o.outDir).c_str());
    return kOk;
}

}  // namespace

void addBenchRenderCommand(CLI::App& app, GlobalOptions& g, int& exitCode) {
    CLI::App* bench = app.get_subcommand("bench");  // addBenchCommand created it
    static BenchRenderOptions o;
    auto* cmd = bench->add_subcommand(
        "render", "The report's table: raster (median cut, variance) vs Monte Carlo, time and error per N");
    addMapLayoutOptions(cmd, g);
    cmd->add_option("--map", o.map, "Environment map")->capture_default_str();
    cmd->add_option("--scenes", o.scenes, "Scenes (builtin:default, builtin:bench or files)")->delimiter(',')->capture_default_str();
    cmd->add_option("--counts", o.counts, "Light counts = Monte Carlo spp")->delimiter(',')->capture_default_str();
    cmd->add_option("--size", o.size, "Image size WxH")->capture_default_str();
    cmd->add_option("--ref-spp", o.refSpp, "Samples per pixel of the converged reference")
        ->check(CLI::Range(2, 1 << 24))
        ->capture_default_str();
    cmd->add_option("--repeat", o.repeat, "Raster renders per measurement (minimum reported)")
        ->check(CLI::Range(1, 100))
        ->capture_default_str();
    cmd->add_option("--max-spp", o.maxSpp, "Upper bound of the spp search (also never above --ref-spp)")
        ->check(CLI::Range(1, 1 << 24));
    cmd->add_option("--estimator", o.estimator, "Monte Carlo estimator: mis or light")
        ->check(CLI::IsMember({"mis", "light"}))
        ->capture_default_str();
    cmd->add_option("--refit", o.refit, kRefitHelp)->check(CLI::IsMember({"none", "irradiance"}))->capture_default_str();
    cmd->add_option("--out-dir", o.outDir, "Output folder")->capture_default_str();
    cmd->add_option("--shadow-res", o.shadowRes, "Shadow map resolution (default: the renderer's, as for render)")
        ->check(CLI::Range(16, 16384));
    auto* soft = cmd->add_flag("--soft", o.soft, "Raster with soft shadows (default on GPUs)");
    cmd->add_flag("--hard", o.hard, "Raster with hard shadows, PCSS for the sun's maps (default on CPU devices)")->excludes(soft);
    addNoSoftSunOption(cmd, o.noSoftSun);
    addPcssMinShareOption(cmd, o.pcssMinShare);
    addPixelFilterOption(cmd, o.pixelFilter);
    cmd->add_option("--specular", o.specular,
                    "Raster specular: split-sum (the renderer's default), lights (the report's method) or both (rows for each)")
        ->check(CLI::IsMember({"split-sum", "lights", "both"}))
        ->capture_default_str();
    cmd->add_flag("--no-search", o.noSearch, "Skip the Monte Carlo ladder (no speedups)");
    cmd->add_flag("--no-traced", o.noTraced, "Skip the ray-traced light sets (the report's rows) and the split errors");
    cmd->add_option("--traced-shape", o.tracedShape,
                    "Ray-traced lights' shadows: point, region (the light's map region), disc, or auto (region when the "
                    "raster's shadows are soft, else point)")
        ->check(CLI::IsMember({"auto", "point", "region", "disc"}))
        ->capture_default_str();
    cmd->callback([&g, &exitCode] { exitCode = runBenchRender(o, g); });
}

}  // namespace envlight::app
