// `envlight bench render`: the report's table (section III: render time per method and light
// count) redone with errors. For each scene: a converged Monte Carlo reference; then for
// N = 4, 16, 64, 256 the raster renderer with median-cut and variance-minimisation lights
// (shadow and shading passes timed apart) and the Monte Carlo renderer with N samples per pixel
// (the report's "PBRT Default" column), each with its relRMSE against the reference on the
// geometry pixels. Headline: how long the Monte Carlo renderer needs to reach the error of the
// largest-N raster render (spp found by doubling, then bisection), over the raster's time.
//
// Outputs in --out-dir: bench_render.md (tables), bench_render.csv (one row per render),
// contact_<scene>.png (rows median / variance / Monte Carlo, columns N, last column the
// reference; one exposure for the whole sheet) and reference_<scene>.exr.
//
// Timing: raster times are the minimum over --repeat renders (GPU timestamps for the passes,
// wall for the whole render() including the read-back); each repeat re-uploads the lights so
// the shadow pass runs every time. Monte Carlo times are the wall time of one render. Both run
// on the same CPU cores when the Vulkan device is lavapipe.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include "app/camera_options.h"
#include "app/commands.h"
#include "app/lightset.h"
#include "core/image/contact_sheet.h"
#include "core/image/image_compare.h"
#include "core/io/image_io.h"
#include "core/reference/reference.h"
#include "gpu/raster.h"

namespace envlight::app {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

struct BenchRenderOptions {
    std::string map = "builtin:sky";
    std::vector<std::string> scenes{"builtin:default", "tests/data/bench_scene.obj"};
    std::vector<int> counts{4, 16, 64, 256};
    std::string size = "480x270";
    int refSpp = 1024;
    int repeat = 3;
    int maxSpp = 1 << 16;
    std::string estimator = "mis";
    std::string outDir = "bench_render";
    bool noSearch = false;
};

struct Row {
    std::string scene, method;
    int n = 0;
    double lightsMs = 0;  // cuts + lights (the SAT is per map, reported once)
    double shadowMs = 0, shadingMs = 0, renderMs = 0;
    ImageMetrics err;
    int shadowRes = 0;
};

struct SearchResult {
    std::string method;  // whose error is the target
    int n = 0;
    double target = 0, rasterMs = 0;
    int spp = 0;
    double mcMs = 0, mcErr = 0;
    bool reached = false;
};

std::string sceneLabel(const std::string& s) {
    if (s.empty() || s == "builtin:default") return "default";
    return fs::path(s).stem().string();
}

std::vector<uint8_t> maskOf(const std::vector<float>& alpha) {
    std::vector<uint8_t> m(alpha.size());
    for (size_t i = 0; i < alpha.size(); ++i) m[i] = alpha[i] > 0.5f;
    return m;
}

std::string fmt(const char* f, double x) {
    char b[64];
    std::snprintf(b, sizeof b, f, x);
    return b;
}

class BenchScene {
public:
    BenchScene(const BenchRenderOptions& o, const std::string& sceneArg, const LoadedMap& lm, LightGenerator& gen,
               GlobalOptions& g)
        : o_(o), label_(sceneLabel(sceneArg)), map_(lm.map), gen_(gen), g_(g), scene_(loadSceneArg(sceneArg)) {
        CameraArgs ca;
        ca.size = o.size;
        camera_ = resolveCamera(ca, scene_);
        mc_ = std::make_unique<ReferenceRenderer>(scene_, map_);
        estimator_ = o.estimator == "light" ? Estimator::Light : Estimator::Mis;
    }

    // Reference as the mean of two independent halves A, B; its own noise is estimated as
    // relRMSE(A, B) / 2: Var(A - B) = 2 s^2 / (R/2) = 4 s^2 / R = 4 Var((A + B) / 2).
    void renderReference() {
        ReferenceOptions ro;
        ro.spp = std::max(1, o_.refSpp / 2);
        ro.estimator = estimator_;
        ro.seed = 1'000'001;
        std::fprintf(stderr, "bench render: %s: reference, 2 x %d spp...\n", label_.c_str(), ro.spp);
        const ReferenceImage a = mc_->render(camera_, ro);
        ro.seed = 1'000'002;
        const ReferenceImage b = mc_->render(camera_, ro);
        refMs_ = (a.seconds + b.seconds) * 1e3;
        ref_ = a;
        for (size_t i = 0; i < ref_.rgb.rgb.size(); ++i) ref_.rgb.rgb[i] = 0.5f * (a.rgb.rgb[i] + b.rgb.rgb[i]);
        mask_ = maskOf(ref_.alpha);
        refNoise_ = compareImages(a.rgb, b.rgb, mask_).relRmse / 2;
        writeExrRgba((fs::path(o_.outDir) / ("reference_" + label_ + ".exr")).string(), ref_.rgb, ref_.alpha);
        std::fprintf(stderr, "bench render: %s: reference %.1f s, estimated own relRMSE %.4g\n", label_.c_str(),
                     refMs_ / 1e3, refNoise_);
    }

    void renderRaster(gpu::RasterRenderer& r) {
        r.setScene(scene_);
        r.setEnvironment(map_);
        r.setCamera(camera_);
        for (Method m : {Method::MedianCut, Method::Variance}) {
            for (int n : o_.counts) {
                LightSetOptions lo;
                lo.method = m;
                lo.count = n;
                const LightSet ls = gen_.generate(lo);
                Row row;
                row.scene = label_;
                row.method = m == Method::MedianCut ? "median cut" : "variance";
                row.n = int(ls.lights.size());
                row.lightsMs = ls.cutsMs + ls.lightsMs;
                row.shadowMs = row.shadingMs = row.renderMs = std::numeric_limits<double>::infinity();
                gpu::RasterImage img;
                for (int k = 0; k < o_.repeat; ++k) {
                    r.setLights(ls.lights);  // stale shadow maps: the shadow pass runs every repeat
                    const auto t0 = Clock::now();
                    img = r.render();
                    row.renderMs = std::min(row.renderMs, msSince(t0));
                    row.shadowMs = std::min(row.shadowMs, r.stats().shadowMs);
                    row.shadingMs = std::min(row.shadingMs, r.stats().shadingMs);
                }
                row.shadowRes = r.stats().shadowResolution;
                row.err = compareImages(ref_.rgb, img.rgb, mask_);
                std::fprintf(stderr, "bench render: %s: %s %d lights: %.1f ms, relRMSE %.4f\n", label_.c_str(),
                             row.method.c_str(), row.n, row.renderMs, row.err.relRmse);
                rows.push_back(row);
                tiles_[{row.method, n}] = std::move(img.rgb);
            }
        }
    }

    // One Monte Carlo render at spp (cached): its metrics and wall time.
    struct McResult {
        ImageMetrics err;
        double ms = 0;
    };
    const McResult& mcAt(int spp, bool keepImage = false, int n = 0) {
        auto it = mcCache_.find(spp);
        if (it != mcCache_.end() && !keepImage) return it->second;
        ReferenceOptions ro;
        ro.spp = spp;
        ro.estimator = estimator_;
        ro.seed = 77 + uint64_t(spp);  // never the reference's seeds
        const ReferenceImage img = mc_->render(camera_, ro);
        mcCache_[spp] = {compareImages(ref_.rgb, img.rgb, mask_), img.seconds * 1e3};
        if (keepImage) tiles_[{"Monte Carlo", n}] = img.rgb;
        return mcCache_[spp];
    }

    void renderMonteCarlo() {
        for (int n : o_.counts) {
            const McResult& mc = mcAt(n, true, n);
            Row row;
            row.scene = label_;
            row.method = "Monte Carlo";
            row.n = n;
            row.renderMs = mc.ms;
            row.err = mc.err;
            std::fprintf(stderr, "bench render: %s: Monte Carlo %d spp: %.1f ms, relRMSE %.4f\n", label_.c_str(), n,
                         mc.ms, mc.err.relRmse);
            rows.push_back(row);
        }
    }

    // Smallest spp whose error is <= target: doubling until it is, then bisection down to 1/16
    // of the bracket (the 1/sqrt(spp) law makes finer steps meaningless against the noise).
    void search() {
        const int nMax = *std::max_element(o_.counts.begin(), o_.counts.end());
        for (const std::string method : {"median cut", "variance"}) {
            const auto r = std::find_if(rows.begin(), rows.end(), [&](const Row& x) {
                return x.method == method && x.n == nMax;
            });
            if (r == rows.end()) continue;
            SearchResult s;
            s.method = method;
            s.n = nMax;
            s.target = r->err.relRmse;
            s.rasterMs = r->renderMs;
            // Past the reference's own spp the measured error is the reference's noise, not the
            // render's: the search stops there.
            const int cap = std::min(o_.maxSpp, o_.refSpp);
            int lo = 0, hi = 1;
            while (mcAt(hi).err.relRmse > s.target && hi < cap) lo = hi, hi = std::min(2 * hi, cap);
            s.reached = mcAt(hi).err.relRmse <= s.target;
            if (s.reached)
                while (hi - lo > std::max(1, hi / 16)) {
                    const int mid = (lo + hi) / 2;
                    (mcAt(mid).err.relRmse <= s.target ? hi : lo) = mid;
                }
            s.spp = hi;
            s.mcErr = mcAt(hi).err.relRmse;
            s.mcMs = mcAt(hi).ms;
            std::fprintf(stderr, "bench render: %s: Monte Carlo reaches %s-%d's relRMSE %.4f at %d spp: %.1f ms\n",
                         label_.c_str(), method.c_str(), nMax, s.target, s.spp, s.mcMs);
            searches.push_back(s);
        }
    }

    void writeContactSheet() const {
        std::vector<std::vector<const EnvMap*>> grid;
        for (const std::string method : {"median cut", "variance", "Monte Carlo"}) {
            std::vector<const EnvMap*> row;
            for (int n : o_.counts) {
                auto it = tiles_.find({method, n});
                row.push_back(it == tiles_.end() ? nullptr : &it->second);
            }
            row.push_back(method == "median cut" ? &ref_.rgb : nullptr);
            grid.push_back(row);
        }
        const double exposure = autoExposure(ref_.rgb);
        writePng((fs::path(o_.outDir) / ("contact_" + label_ + ".png")).string(), contactSheet(grid, exposure));
    }

    const std::string& label() const { return label_; }
    const Camera& camera() const { return camera_; }
    const Scene& scene() const { return scene_; }
    double refMs() const { return refMs_; }
    double refNoise() const { return refNoise_; }

    std::vector<Row> rows;
    std::vector<SearchResult> searches;

private:
    const BenchRenderOptions& o_;
    std::string label_;
    const EnvMap& map_;
    LightGenerator& gen_;
    GlobalOptions& g_;
    Scene scene_;
    Camera camera_;
    Estimator estimator_ = Estimator::Mis;
    std::unique_ptr<ReferenceRenderer> mc_;
    ReferenceImage ref_;
    std::vector<uint8_t> mask_;
    double refMs_ = 0, refNoise_ = 0;
    std::map<int, McResult> mcCache_;
    std::map<std::pair<std::string, int>, EnvMap> tiles_;
};

int runBenchRender(const BenchRenderOptions& o, GlobalOptions& g) {
    for (int n : o.counts)
        if (n < 1) throw std::invalid_argument("--counts: every count must be >= 1");
    if (o.counts.empty()) throw std::invalid_argument("--counts: at least one count");
    int w, h;
    parseSize(o.size, w, h);
    std::error_code ec;
    fs::create_directories(o.outDir, ec);
    if (!fs::is_directory(o.outDir)) throw InputError(o.outDir + ": cannot create the output folder");
    const LoadedMap lm = loadMapArg(o.map, g);
    LightGenerator gen(lm.map, parseWeighting(g.weighting), g);
    gpu::RasterRenderer raster(context(g));
    const std::string device = context(g).info.name;

    std::vector<std::unique_ptr<BenchScene>> scenes;
    for (const std::string& s : o.scenes) {
        auto b = std::make_unique<BenchScene>(o, s, lm, gen, g);
        b->renderReference();
        b->renderRaster(raster);
        b->renderMonteCarlo();
        if (!o.noSearch) b->search();
        b->writeContactSheet();
        scenes.push_back(std::move(b));
    }

    // CSV: one row per render.
    std::ostringstream csv;
    csv << "scene,method,n,lights_ms,shadow_pass_ms,shading_pass_ms,render_ms,relrmse,relmse,psnr,bias,shadow_res\n";
    for (const auto& s : scenes)
        for (const Row& r : s->rows)
            csv << r.scene << "," << r.method << "," << r.n << "," << r.lightsMs << "," << r.shadowMs << ","
                << r.shadingMs << "," << r.renderMs << "," << r.err.relRmse << "," << r.err.relMse << "," << r.err.psnr << "," << r.err.bias
                << "," << r.shadowRes << "\n";
    writeFileAtomic((fs::path(o.outDir) / "bench_render.csv").string(), csv.str());

    // Markdown: the report's table (rows N, columns methods), times and errors.
    std::ostringstream md;
    md << "# envlight bench render\n\n";
    md << "Map `" << lm.map.source << "` (" << lm.map.width << "x" << lm.map.height << "), image " << w << "x" << h
       << ", raster on " << device << " (minimum of " << o.repeat << " renders), Monte Carlo on the CPU ("
       << estimatorName(o.estimator == "light" ? Estimator::Light : Estimator::Mis)
       << ", stratified). Error: relRMSE = sqrt(sum (t-r)^2 / sum r^2) over the geometry pixels against a "
       << o.refSpp << "-spp Monte Carlo reference (`envlight compare --mask geometry`); relMSE = mean (t-r)^2 / (r^2 + "
          "0.01), which a single bright glint cannot dominate. Light generation: SAT "
       << fmt("%.1f", gen.satMs()) << " ms (" << gen.satHow() << "), cuts " << gen.cutsHow() << ".\n\n";
    for (const auto& s : scenes) {
        md << "## Scene " << s->label() << " (" << s->scene().triangleCount() << " triangles)\n\n";
        md << "Reference: " << fmt("%.1f", s->refMs() / 1e3) << " s, its own estimated relRMSE "
           << fmt("%.2g", s->refNoise()) << ".\n\n";
        md << "| lights / spp | median cut: ms (shadow + shading) | relRMSE | relMSE | variance: ms (shadow + shading) "
              "| relRMSE | relMSE | Monte Carlo: ms | relRMSE | relMSE |\n|---|---|---|---|---|---|---|---|---|---|\n";
        for (int n : o.counts) {
            md << "| " << n;
            for (const std::string method : {"median cut", "variance", "Monte Carlo"}) {
                const auto r = std::find_if(s->rows.begin(), s->rows.end(),
                                            [&](const Row& x) { return x.method == method && x.n == n; });
                if (r == s->rows.end()) {
                    md << " | | | ";
                    continue;
                }
                md << " | " << fmt("%.1f", r->renderMs);
                if (method != "Monte Carlo")
                    md << " (" << fmt("%.1f", r->shadowMs) << " + " << fmt("%.1f", r->shadingMs) << ")";
                md << " | " << fmt("%.4f", r->err.relRmse) << " | " << fmt("%.2e", r->err.relMse);
            }
            md << " |\n";
        }
        md << "\n";
        for (const SearchResult& sr : s->searches) {
            md << "- Monte Carlo reaches the relRMSE of " << sr.method << " with " << sr.n << " lights ("
               << fmt("%.4f", sr.target) << ", " << fmt("%.1f", sr.rasterMs) << " ms) ";
            if (sr.reached)
                md << "at " << sr.spp << " spp in " << fmt("%.1f", sr.mcMs) << " ms: **raster speedup "
                   << fmt("%.2f", sr.mcMs / sr.rasterMs) << "x** (Monte Carlo time / raster time)";
            else
                md << "not within " << sr.spp << " spp (" << fmt("%.4f", sr.mcErr) << " there; the search stops at "
                   << "min(--max-spp, --ref-spp))";
            if (sr.target < 2 * s->refNoise()) md << " (target below twice the reference's own noise: unreliable)";
            md << ".\n";
        }
        md << "\n![contact sheet](contact_" << s->label()
           << ".png)\n\nContact sheet rows: median cut, variance, Monte Carlo; columns: N = ";
        for (size_t i = 0; i < o.counts.size(); ++i) md << (i ? ", " : "") << o.counts[i];
        md << "; last column: the reference. One exposure for all tiles.\n\n";
    }
    writeFileAtomic((fs::path(o.outDir) / "bench_render.md").string(), md.str());
    std::printf("%s", md.str().c_str());
    std::printf("wrote %s/bench_render.md, bench_render.csv, contact_*.png, reference_*.exr\n", o.outDir.c_str());
    return kOk;
}

}  // namespace

void addBenchRenderCommand(CLI::App& app, GlobalOptions& g, int& exitCode) {
    CLI::App* bench = app.get_subcommand("bench");  // addBenchCommand created it
    static BenchRenderOptions o;
    auto* cmd = bench->add_subcommand(
        "render", "The report's table: raster (median cut, variance) vs Monte Carlo, time and error per N");
    cmd->add_option("--map", o.map, "Environment map")->capture_default_str();
    cmd->add_option("--scenes", o.scenes, "Scenes (builtin:default or files)")->delimiter(',')->capture_default_str();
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
    cmd->add_option("--out-dir", o.outDir, "Output folder")->capture_default_str();
    cmd->add_flag("--no-search", o.noSearch, "Skip the spp search (the headline speedup)");
    cmd->callback([&g, &exitCode] { exitCode = runBenchRender(o, g); });
}

}  // namespace envlight::app
