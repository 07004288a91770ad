#include "core/reference/reference.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <glm/geometric.hpp>

#include "core/rng.h"

namespace envlight {

const char* pixelSamplerName(PixelSampler s) { return s == PixelSampler::Stratified ? "stratified" : "independent"; }
const char* estimatorName(Estimator e) { return e == Estimator::Mis ? "mis" : "light"; }

ReferenceRenderer::ReferenceRenderer(const Scene& scene, const EnvMap& map)
    : scene_(scene), sampler_(map), rays_(scene) {
    for (const Material& m : scene.materials) params_.push_back(shadingParams(m));
    if (params_.empty()) params_.push_back(shadingParams(Material{}));
}

glm::dvec3 ReferenceRenderer::radiance(const glm::dvec3& origin, const glm::dvec3& dir, uint64_t stream,
                                       const ReferenceOptions& o, bool* hitOut, int64_t* shadowRays) const {
    const RayHit h = rays_.intersect(origin, dir);
    if (hitOut) *hitOut = h.hit;
    if (!h.hit) return sampler_.radiance(dir);
    const SurfacePoint sp = rays_.surface(h);
    const glm::dvec3 v = -dir;
    // Two-sided: both normals flipped toward the viewer (brdf.h).
    glm::dvec3 ns = sp.shadingNormal, ng = sp.geometricNormal;
    if (glm::dot(ns, v) < 0) ns = -ns;
    if (glm::dot(ng, v) < 0) ng = -ng;
    const ShadingParams& mat = params_[std::min<size_t>(sp.material, params_.size() - 1)];
    const glm::dvec3 shadowOrigin = sp.position + rays_.rayEpsilon() * ng;

    Pcg32 rng(o.seed, stream);
    const int S = o.spp;
    const bool mis = o.estimator == Estimator::Mis;
    // Per-pixel Cranley-Patterson shifts of the 2D sets (reference.h): one for the map samples,
    // one for the BRDF samples.
    double shift[4] = {0, 0, 0, 0};
    if (o.sampler == PixelSampler::Stratified)
        for (int k = 0; k < (mis ? 4 : 2); ++k) shift[k] = rng.uniform();
    auto point = [&](int i, int k, double& a, double& b) {
        if (o.sampler == PixelSampler::Stratified) {
            a = (i + 0.5) / S + shift[k];
            b = radicalInverse2(uint32_t(i)) + shift[k + 1];
            a -= std::floor(a);
            b -= std::floor(b);
        } else {
            a = rng.uniform();
            b = rng.uniform();
        }
    };
    glm::dvec3 sum(0.0);
    int64_t rays = 0;
    auto visible = [&](const glm::dvec3& l) {
        ++rays;
        return !rays_.occluded(shadowOrigin, l);
    };
    // Power heuristic weight of the technique with density pa against pb.
    auto power = [](double pa, double pb) { return pa * pa / (pa * pa + pb * pb); };
    for (int i = 0; i < S; ++i) {
        double u1, u2;
        point(i, 0, u1, u2);
        const EnvSample s = sampler_.sample(u1, u2);
        if (s.pdf > 0 && glm::dot(ng, s.direction) > 0) {  // behind the visible side: V = 0 (header)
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
        if (glm::dot(ng, l) <= 0) continue;
        const double pb = brdfPdf(mat, ns, v, l, o.terms);
        if (!(pb > 0)) continue;
        const glm::dvec3 fcos = brdfCos(mat, ns, v, l, o.terms);
        if (!(fcos.x > 0 || fcos.y > 0 || fcos.z > 0)) continue;
        double pa;
        const glm::dvec3 Le = sampler_.radianceAndPdf(l, pa);
        if (!(Le.x > 0 || Le.y > 0 || Le.z > 0) || !visible(l)) continue;
        sum += fcos * Le * (power(pb, pa) / pb);
    }
    if (shadowRays) *shadowRays += rays;
    return sum / double(S);
}

ReferenceImage ReferenceRenderer::render(const Camera& camera, const ReferenceOptions& o) const {
    if (o.spp < 1) throw std::logic_error("--spp must be at least 1");
    if (camera.width <= 0 || camera.height <= 0) throw std::logic_error("image size must be positive");
    const int W = camera.width, H = camera.height;
    ReferenceImage img;
    img.rgb.width = W;
    img.rgb.height = H;
    img.rgb.rgb.assign(size_t(W) * size_t(H) * 3, 0.0f);
    img.rgb.source = "reference";
    img.alpha.assign(size_t(W) * size_t(H), 0.0f);

    int threads = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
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
                bool hit = false;
                const glm::dvec3 d = cameraRayDirection(camera, x + 0.5, y + 0.5);
                const glm::dvec3 L = radiance(camera.eye, d, uint64_t(k), o, &hit, &rays);
                img.rgb.rgb[3 * k] = float(L.x);
                img.rgb.rgb[3 * k + 1] = float(L.y);
                img.rgb.rgb[3 * k + 2] = float(L.z);
                img.alpha[k] = hit ? 1.0f : 0.0f;
            }
            const int done = rowsDone.fetch_add(1) + 1;
            if (o.progress) {
                const int pct = int(100.0 * done / H);
                std::lock_guard<std::mutex> lock(progressMutex);
                if (pct > lastReported) {
                    lastReported = pct;
                    o.progress(double(done) / H);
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

}  // namespace envlight
