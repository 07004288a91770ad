// The shading model of every envlight renderer (the Vulkan raster renderer's fragment shader and
// the Monte Carlo reference), in one place so that the two stay comparable. Direct lighting only.
//
//   f(l, v) = (1 - metallic) baseColor / pi                      Lambert
//           + D(h) Vis(l, v) F(v . h)                            GGX microfacet specular
//
//   alpha = max(roughness^2, kMinAlpha)    (perceptual roughness, as glTF; the floor keeps D finite)
//   D     = alpha^2 / (pi ((n.h)^2 (alpha^2 - 1) + 1)^2)          Trowbridge-Reitz / GGX
//   Vis   = G2 / (4 (n.l)(n.v)) with height-correlated Smith G2:
//           Vis = 0.5 / ((n.l) sqrt((n.v)^2 (1 - alpha^2) + alpha^2) + (n.v) sqrt((n.l)^2 (1 - alpha^2) + alpha^2))
//   F     = F0 + (1 - F0)(1 - v.h)^5,  F0 = mix(0.04, baseColor, metallic)   (Schlick)
//
// Outgoing radiance from one directional light of irradiance E (at normal incidence) and
// direction l: L = f(l, v) E max(n.l, 0); from an environment of radiance Le:
// L = integral of f(l, v) Le(l) max(n.l, 0) dl. The two are the same when the environment is
// the sum of the lights' deltas, which is what makes the raster and the reference comparable.
//
// Two-sided: renderers flip n toward the viewer before calling (n.v >= 0). n.v is clamped to
// kMinCos so that grazing views of the silhouette stay finite.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "core/frame.h"
#include "core/scene.h"

namespace envlight {

constexpr double kMinAlpha = 1e-3;
constexpr double kMinCos = 1e-4;

struct ShadingParams {
    glm::dvec3 diffuse{0.0};  // (1 - metallic) baseColor: the Lambert albedo
    glm::dvec3 f0{0.04};
    double alpha = 1.0;
};

inline ShadingParams shadingParams(const Material& m) {
    ShadingParams p;
    const glm::dvec3 base(m.baseColor);
    const double metallic = std::clamp(double(m.metallic), 0.0, 1.0);
    const double rough = std::clamp(double(m.roughness), 0.0, 1.0);
    p.diffuse = (1.0 - metallic) * base;
    p.f0 = glm::dvec3(0.04) * (1.0 - metallic) + base * metallic;
    p.alpha = std::max(rough * rough, kMinAlpha);
    return p;
}

// Which terms of f to evaluate: the furnace tests switch specular off to get a pure Lambert
// surface, whose expected value is exactly its albedo.
struct ShadingTerms {
    bool diffuse = true;
    bool specular = true;
};

inline double ggxD(double nh, double alpha) {
    const double a2 = alpha * alpha;
    const double t = nh * nh * (a2 - 1.0) + 1.0;
    return a2 / (kPi * t * t);
}

inline double smithVisCorrelated(double nl, double nv, double alpha) {
    const double a2 = alpha * alpha;
    const double gv = nl * std::sqrt(nv * nv * (1.0 - a2) + a2);
    const double gl = nv * std::sqrt(nl * nl * (1.0 - a2) + a2);
    return 0.5 / (gv + gl);
}

// f(l, v) * max(n.l, 0) for unit n, v, l with n.v >= 0 (flipped by the caller); 0 below the
// horizon of n.
inline glm::dvec3 brdfCos(const ShadingParams& p, const glm::dvec3& n, const glm::dvec3& v, const glm::dvec3& l,
                          ShadingTerms terms = {}) {
    const double nl = glm::dot(n, l);
    if (nl <= 0.0) return glm::dvec3(0.0);
    glm::dvec3 f(0.0);
    if (terms.diffuse) f += p.diffuse * (1.0 / kPi);
    if (terms.specular) {
        const double nv = std::max(glm::dot(n, v), kMinCos);
        glm::dvec3 h = v + l;
        const double hl = glm::length(h);
        if (hl > 0.0) {
            h /= hl;
            const double nh = std::max(glm::dot(n, h), 0.0);
            const double vh = std::clamp(glm::dot(v, h), 0.0, 1.0);
            const double fw = std::pow(1.0 - vh, 5.0);
            const glm::dvec3 F = p.f0 + (glm::dvec3(1.0) - p.f0) * fw;
            f += F * (ggxD(nh, p.alpha) * smithVisCorrelated(nl, nv, p.alpha));
        }
    }
    return f * nl;
}

}  // namespace envlight
