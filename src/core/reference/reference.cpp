#include "core/reference/reference.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <thread>

#include <glm/geometric.hpp>

#include "core/image/map_filter.h"

namespace envlight {

const char* pixelSamplerName(PixelSampler s) { return s == PixelSampler::Stratified ? "stratified" : "independent"; }
const char* estimatorName(Estimator e) { return e == Estimator::Mis ? "mis" : "light"; }

void stratifiedPoint(int i, int n, double sa, double sb, double& a, double& b) {
    a = (i + 0.5) / n + sa;
    b = radicalInverse2(uint32_t(i)) + sb;
    a -= std::floor(a);
    b -= std::floor(b);
}

std::vector<ShadingParams> sceneShadingParams(const Scene& scene) {
    std::vector<ShadingParams> params;
    for (const Material& m : scene.materials) params.push_back(shadingParams(m));
    if (params.empty()) params.push_back(shadingParams(Material{}));
    return params;
}

ReferenceImage renderPixels(const Camera& camera, int threadCount, const std::function<void(double)>& progress,
                            const std::function<PixelValue(int, int, size_t, int64_t&)>& pixel) {
    if (camera.width <= 0 || camera.height <= 0) throw std::logic_error("image size must be positive");
    const int W = camera.width, H = camera.height;
    ReferenceImage img;
    img.rgb.width = W;
    img.rgb.height = H;
    img.rgb.rgb.assign(size_t(W) * size_t(H) * 3, 0.0f);
    img.rgb.source = "reference";
    img.alpha.assign(size_t(W) * size_t(H), 0.0f);

    int threads = threadCount > 0 ? threadCount : int(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::min(threads, H);
    std::atomic<int> nextRow{0}, rowsDone{0};
    std::atomic<int64_t> totalRays{0};
    std::mutex progressMutex;
    int lastReported = 0;  // in percent, under progressMutex
    const auto t0 = std::chrono::steady_clock::now();
    auto worker = [&] {
        int64_t rays = 0;
        for (int y; (y = nextRow.fetch_add(1)) < H;) {
            for (int x = 0; x < W; ++x) {
                const size_t k = size_t(y) * size_t(W) + size_t(x);
                const PixelValue p = pixel(x, y, k, rays);
                img.rgb.rgb[3 * k] = float(p.rgb.x);
                img.rgb.rgb[3 * k + 1] = float(p.rgb.y);
                img.rgb.rgb[3 * k + 2] = float(p.rgb.z);
                img.alpha[k] = p.alpha;
            }
            const int done = rowsDone.fetch_add(1) + 1;
            if (progress) {
                const int pct = int(100.0 * done / H);
                std::lock_guard<std::mutex> lock(progressMutex);
                if (pct > lastReported) {
                    lastReported = pct;
                    progress(double(done) / H);
                }
            }
        }
        totalRays += rays;
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
    img.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    img.shadowRays = totalRays.load();
    return img;
}

ReferenceRenderer::ReferenceRenderer(const Scene& scene, const EnvMap& map)
    : scene_(scene), sampler_(map), rays_(scene), params_(sceneShadingParams(scene)) {}

glm::dvec3 ReferenceRenderer::estimate(const ViewedPoint& p, const glm::dvec3& dir, Pcg32& rng, const double* shift,
                                       int i0, int i1, const ReferenceOptions& o, int64_t& rays) const {
    const glm::dvec3 v = -dir;
    const glm::dvec3& ns = p.ns;
    const ShadingParams& mat = materialOf(params_, p.surface.material);
    const int S = o.spp;
    const bool mis = o.estimator == Estimator::Mis;
    auto point = [&](int i, int k, double& a, double& b) {
        if (o.sampler == PixelSampler::Stratified) {
            stratifiedPoint(i, S, shift[k], shift[k + 1], a, b);
        } else {
            a = rng.uniform();
            b = rng.uniform();
        }
    };
    glm::dvec3 sum(0.0);
    auto visible = [&](const glm::dvec3& l) {
        ++rays;
        return !rays_.occluded(p.shadowOrigin, l);
    };
    // Power heuristic weight of the technique with density pa against pb.
    auto power = [](double pa, double pb) { return pa * pa / (pa * pa + pb * pb); };
    for (int i = i0; i < i1; ++i) {
        double u1, u2;
        point(i, 0, u1, u2);
        const EnvSample s = sampler_.sample(u1, u2);
        if (s.pdf > 0 && p.lit(s.direction)) {  // behind the visible side: V = 0 (header)
            const glm::dvec3 fcos = brdfCos(mat, ns, v, s.direction, o.terms);
            // No shadow ray for a zero term.
            if ((fcos.x > 0 || fcos.y > 0 || fcos.z > 0) && visible(s.direction)) {
                const double w = mis ? power(s.pdf, brdfPdf(mat, ns, v, s.direction, o.terms)) : 1.0;
                sum += fcos * s.radiance * (w / s.pdf);
            }
        }
        if (!mis) continue;
        // The lobe choice is an independent uniform: tied to the 2D set it would restrict each
        // lobe to part of the set, which biases it.
        const double u0 = rng.uniform();
        double b1, b2;
        point(i, 2, b1, b2);
        const glm::dvec3 l = brdfSample(mat, ns, v, u0, b1, b2, o.terms);
        if (!p.lit(l)) continue;
        const double pb = brdfPdf(mat, ns, v, l, o.terms);
        if (!(pb > 0)) continue;
        const glm::dvec3 fcos = brdfCos(mat, ns, v, l, o.terms);
        if (!(fcos.x > 0 || fcos.y > 0 || fcos.z > 0)) continue;
        double pa;
        const glm::dvec3 Le = sampler_.radianceAndPdf(l, pa);
        if (!(Le.x > 0 || Le.y > 0 || Le.z > 0) || !visible(l)) continue;
        sum += fcos * Le * (power(pb, pa) / pb);
    }
    return sum;
}

namespace {
// Per-pixel Cranley-Patterson shifts of the 2D sets (header): one for the map samples, one for
// the BRDF samples.
void drawShifts(const ReferenceOptions& o, Pcg32& rng, double shift[4]) {
    std::fill(shift, shift + 4, 0.0);
    if (o.sampler == PixelSampler::Stratified)
        for (int k = 0; k < (o.estimator == Estimator::Mis ? 4 : 2); ++k) shift[k] = rng.uniform();
}
}  // namespace

glm::dvec3 ReferenceRenderer::radiance(const glm::dvec3& origin, const glm::dvec3& dir, uint64_t stream,
                                       const ReferenceOptions& o, bool* hitOut, int64_t* shadowRays) const {
    const RayHit h = rays_.intersect(origin, dir);
    if (hitOut) *hitOut = h.hit;
    if (!h.hit) return bilinearRadiance(sampler_.map(), dir);  // the raster's background, not the estimator's
    Pcg32 rng(o.seed, stream);
    double shift[4];
    drawShifts(o, rng, shift);
    int64_t rays = 0;
    const glm::dvec3 sum = estimate(rays_.view(h, dir), dir, rng, shift, 0, o.spp, o, rays);
    if (shadowRays) *shadowRays += rays;
    return sum / double(o.spp);
}

PixelValue ReferenceRenderer::boxPixel(const Camera& camera, int x, int y, size_t k, const ReferenceOptions& o,
                                       int64_t& rays) const {
    const int S = o.spp;
    Pcg32 rng(o.seed, uint64_t(k));
    double shift[4];
    drawShifts(o, rng, shift);
    // The sub-pixel set's shift and its pairing with the map samples (header).
    double sx = 0, sy = 0;
    thread_local std::vector<int> perm;
    if (o.sampler == PixelSampler::Stratified) {
        sx = rng.uniform(), sy = rng.uniform();
        perm.resize(size_t(S));
        std::iota(perm.begin(), perm.end(), 0);
        for (int i = S - 1; i > 0; --i) std::swap(perm[size_t(i)], perm[size_t(rng.uniform() * (i + 1))]);
    }
    glm::dvec3 sum(0.0);
    int hits = 0;
    for (int i = 0; i < S; ++i) {
        double px, py;
        if (o.sampler == PixelSampler::Stratified) {
            stratifiedPoint(perm[size_t(i)], S, sx, sy, px, py);
        } else {
            px = rng.uniform();
            py = rng.uniform();
        }
        const glm::dvec3 d = cameraRayDirection(camera, x + px, y + py);
        const RayHit h = rays_.intersect(camera.eye, d);
        if (!h.hit) {
            sum += bilinearRadiance(sampler_.map(), d);
            continue;
        }
        ++hits;
        sum += estimate(rays_.view(h, d), d, rng, shift, i, i + 1, o, rays);
    }
    return {sum / double(S), float(double(hits) / S)};
}

ReferenceImage ReferenceRenderer::render(const Camera& camera, const ReferenceOptions& o) const {
    if (o.spp < 1) throw std::logic_error("--spp must be at least 1");
    return renderPixels(camera, o.threads, o.progress, [&](int x, int y, size_t k, int64_t& rays) {
        if (o.filter == PixelFilter::Box) return boxPixel(camera, x, y, k, o, rays);
        bool hit = false;
        const glm::dvec3 d = cameraRayDirection(camera, x + 0.5, y + 0.5);
        const glm::dvec3 L = radiance(camera.eye, d, uint64_t(k), o, &hit, &rays);
        return PixelValue{L, hit ? 1.0f : 0.0f};
    });
}

}  // namespace envlight
