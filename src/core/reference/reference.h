// The Monte Carlo reference renderer: the raster renderer's scene, camera and shading model
// (brdf.h), lit by the full environment map instead of N directional lights, with exact
// visibility by ray casting (ray_scene.h). Direct lighting only, like the raster renderer, so
// the two converge to the same image as N grows and their difference is the light-set error.
//
// Per pixel (PixelFilter::Centre, the default): one camera ray through the pixel centre (the
// raster's sample position, so edges match and the comparison measures lighting, not
// anti-aliasing). PixelFilter::Box instead estimates the pixel's average over its area (the box
// filter of other renderers' ground truths): each of the S samples has its own camera ray through
// a sub-pixel point and one map sample (two with MIS) at what it hits, so
//     L^ = (1/S) sum_i [ hit_i ? estimator term i at x_i : Le(d_i) ],  alpha = (hits) / S.
// The sub-pixel points are a second stratified set (same construction, own shift), paired with
// the map samples through a per-pixel random permutation, so that the two sets' shared structure
// does not tie a sub-pixel position to a map direction; each pair stays uniform in both, so the
// estimator stays unbiased for the pixel average. A miss returns the map's
// bilinear radiance (bilinearRadiance, the background as the raster draws it; the estimator
// itself reads the map piecewise constant). A hit at point x with normals flipped toward
// the viewer v estimates
//     L(x, v) = integral over the sphere of f(l, v) Le(l) max(n.l, 0) V(x, l) dl
// with S samples l_i of the map's importance distribution (env_sampler.h, density pdf):
//     L^ = (1/S) sum_i f(l_i, v) Le(l_i) max(n.l_i, 0) V(x, l_i) / pdf(l_i).
// It is unbiased wherever pdf > 0 covers Le > 0 (always: pdf = Y / T, see env_sampler.h).
// V = 0 also for l below the geometric surface (n_g.l <= 0 with n_g flipped toward v): such a
// light would reach the visible side only through the surface itself. Shadow rays start
// rayEpsilon() along n_g.
//
// Determinism: pixel k's samples come from Pcg32(seed, k) only (rng.h), so an image is
// bit-identical for a given (scene, map, camera, spp, seed, sampler, filter) whatever the thread
// count.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include "core/render/brdf.h"
#include "core/render/pixel_filter.h"
#include "core/reference/env_sampler.h"
#include "core/envmap.h"
#include "core/reference/ray_scene.h"
#include "core/rng.h"
#include "core/scene/scene.h"

namespace envlight {

enum class PixelSampler {
    // S points of a 2D (0,1)-style set per pixel: x_i = (i + 1/2) / S, y_i = radicalInverse2(i),
    // both shifted by the same per-pixel uniform offset modulo 1 (Cranley-Patterson rotation).
    // Each point is marginally uniform (the shift is), so the estimator stays unbiased; the set
    // is stratified, which lowers the variance of smooth integrands below the 1/S of
    // independent samples.
    Stratified,
    // Independent uniform pairs: the textbook estimator, variance exactly Var(X) / S.
    Independent,
};
const char* pixelSamplerName(PixelSampler s);

enum class Estimator {
    // Map importance sampling only: L^ above. One shadow ray per sample.
    Light,
    // Multiple importance sampling (Veach 1997): each of the S samples is one map sample l_a
    // (pdf p_a) plus one BRDF sample l_b (brdf.h, pdf p_b), weighted by the power heuristic
    // w_a = p_a^2 / (p_a^2 + p_b^2) evaluated at each direction with both densities:
    //   L^ = (1/S) sum_i [ w_a(l_a) g(l_a) / p_a(l_a) + w_b(l_b) g(l_b) / p_b(l_b) ],
    //   g = f Le max(n.l, 0) V. Unbiased because w_a + w_b = 1 wherever g != 0 and each
    // technique covers where its weight is non-zero. The BRDF technique saves glossy
    // highlights of dim, wide map regions that the map's density rarely proposes. Two shadow
    // rays per sample (the map radiance of l_b is a pixel lookup, as for camera rays).
    Mis,
};
const char* estimatorName(Estimator e);

// PixelFilter (core/render/pixel_filter.h, shared with the raster): Centre = one camera ray
// through the pixel centre (the raster's sample position); Box = the average over the pixel's
// area (box filter, as other renderers' ground truths), stratified sub-pixel positions.

// The 2D stratified set of PixelSampler::Stratified, point i of n with Cranley-Patterson shifts
// (sa, sb): ((i + 1/2) / n + sa, radicalInverse2(i) + sb) modulo 1.
void stratifiedPoint(int i, int n, double sa, double sb, double& a, double& b);

struct ReferenceOptions {
    int spp = 64;
    Estimator estimator = Estimator::Light;
    uint64_t seed = 0;
    int threads = 0;  // 0: hardware concurrency
    PixelSampler sampler = PixelSampler::Stratified;
    ShadingTerms terms;
    PixelFilter filter = PixelFilter::Centre;  // Box: each of the spp samples its own camera ray
    // Called from worker threads (serialised) with the fraction of rows done, at most ~every 1%.
    std::function<void(double)> progress;
};

struct ReferenceImage {
    EnvMap rgb;                // width x height linear RGB, row 0 at the top
    std::vector<float> alpha;  // 1 where the camera ray hit geometry, 0 on the background
    double seconds = 0;        // wall time of the sampling loop
    int64_t shadowRays = 0;
};

// The renderers' shared image loop: rows handed to `threads` workers (0: hardware concurrency),
// progress as ReferenceOptions::progress; pixel(x, y, k = y * width + x, shadowRays) returns the
// pixel's radiance and sets its alpha. Throws std::logic_error for a camera with a
// non-positive size.
struct PixelValue {
    glm::dvec3 rgb{0.0};
    float alpha = 0.0f;
};
ReferenceImage renderPixels(const Camera& camera, int threads, const std::function<void(double)>& progress,
                            const std::function<PixelValue(int x, int y, size_t k, int64_t& shadowRays)>& pixel);

// ShadingParams per scene material (a default material when the scene has none), and the one
// a surface point uses.
std::vector<ShadingParams> sceneShadingParams(const Scene& scene);
inline const ShadingParams& materialOf(const std::vector<ShadingParams>& params, uint32_t material) {
    return params[std::min<size_t>(material, params.size() - 1)];
}

class ReferenceRenderer {
public:
    // Both must outlive the renderer. Throws std::runtime_error if Embree fails.
    ReferenceRenderer(const Scene& scene, const EnvMap& map);

    // Throws std::logic_error for spp < 1 or a camera with a non-positive size.
    ReferenceImage render(const Camera& camera, const ReferenceOptions& options) const;

    // The estimate L^ for one camera ray (origin, unit direction), with the S samples of
    // `options` drawn from Pcg32(options.seed, stream). *hit reports whether it hit geometry.
    glm::dvec3 radiance(const glm::dvec3& origin, const glm::dvec3& direction, uint64_t stream,
                        const ReferenceOptions& options, bool* hit = nullptr, int64_t* shadowRays = nullptr) const;

    const EnvSampler& sampler() const { return sampler_; }
    const RayScene& rays() const { return rays_; }

private:
    // Sum (not mean) of the estimator's terms i in [i0, i1) of S at p, seen along `direction`;
    // shift: the per-pixel shifts of the map (and BRDF) sets.
    glm::dvec3 estimate(const ViewedPoint& p, const glm::dvec3& direction, Pcg32& rng, const double* shift, int i0,
                        int i1, const ReferenceOptions& options, int64_t& shadowRays) const;
    PixelValue boxPixel(const Camera& camera, int x, int y, size_t k, const ReferenceOptions& options,
                        int64_t& shadowRays) const;

    const Scene& scene_;
    EnvSampler sampler_;
    RayScene rays_;
    std::vector<ShadingParams> params_;
};

}  // namespace envlight
