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
//   F     = F0 + (F90 - F0)(1 - v.h)^5                                     (Schlick)
//   F0    = mix(0.04 specular, baseColor, metallic),  F90 = mix(specular, 1, metallic)
//
// specular (Material::specular, glTF KHR_materials_specular's specularFactor) scales the
// dielectric part's Fresnel only: F = (1 - metallic) specular (0.04 + 0.96 w) + metallic
// (baseColor + (1 - baseColor) w), w = (1 - v.h)^5, which is the line above regrouped. With
// specular = 1 it is the usual F0 = mix(0.04, baseColor, metallic), F90 = 1. With specular = 0
// and metallic = 0, F90 = 0: no specular lobe at all, a pure Lambert surface, and every renderer
// skips the lobe (and the reference never samples it).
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

#include "core/envmap.h"
#include "core/frame.h"
#include "core/scene/scene.h"

namespace envlight {

constexpr double kMinAlpha = 1e-3;
constexpr double kMinCos = 1e-4;

struct ShadingParams {
    glm::dvec3 diffuse{0.0};  // (1 - metallic) baseColor: the Lambert albedo
    glm::dvec3 f0{0.04};
    double f90 = 1.0;  // 0: no specular lobe (pure Lambert)
    double alpha = 1.0;
};

inline ShadingParams shadingParams(const Material& m) {
    ShadingParams p;
    const glm::dvec3 base(m.baseColor);
    const double metallic = std::clamp(double(m.metallic), 0.0, 1.0);
    const double rough = std::clamp(double(m.roughness), 0.0, 1.0);
    const double specular = std::clamp(double(m.specular), 0.0, 1.0);
    p.diffuse = (1.0 - metallic) * base;
    p.f0 = glm::dvec3(0.04 * specular) * (1.0 - metallic) + base * metallic;
    p.f90 = specular * (1.0 - metallic) + metallic;
    p.alpha = std::max(rough * rough, kMinAlpha);
    return p;
}

// Which terms of f to evaluate: the furnace tests switch specular off to get a pure Lambert
// surface, whose expected value is exactly its albedo (a material with specular 0 is the same
// thing, chosen by the scene instead of by the renderer).
struct ShadingTerms {
    bool diffuse = true;
    bool specular = true;
};

inline bool hasSpecularLobe(const ShadingParams& p) { return p.f90 > 0.0; }

inline double pow5(double x) {
    const double x2 = x * x;
    return x2 * x2 * x;
}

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

// brdfCos's GGX term in the parts that do not depend on the material's colours: the term is
// F D V n.l with F = f0 + (f90 - f0) fw; returns D V and sets fw = (1 - v.h)^5 (both 0 where
// v + l = 0). nl = n.l > 0.
inline double ggxParts(const ShadingParams& p, const glm::dvec3& n, const glm::dvec3& v, const glm::dvec3& l, double nl,
                       double* fw) {
    const double nv = std::max(glm::dot(n, v), kMinCos);
    glm::dvec3 h = v + l;
    const double hl = glm::length(h);
    *fw = 0;
    if (!(hl > 0.0)) return 0.0;
    h /= hl;
    const double nh = std::max(glm::dot(n, h), 0.0);
    const double vh = std::clamp(glm::dot(v, h), 0.0, 1.0);
    *fw = pow5(1.0 - vh);
    return ggxD(nh, p.alpha) * smithVisCorrelated(nl, nv, p.alpha);
}

// f(l, v) * max(n.l, 0) for unit n, v, l with n.v >= 0 (flipped by the caller); 0 below the
// horizon of n.
inline glm::dvec3 brdfCos(const ShadingParams& p, const glm::dvec3& n, const glm::dvec3& v, const glm::dvec3& l,
                          ShadingTerms terms = {}) {
    const double nl = glm::dot(n, l);
    if (nl <= 0.0) return glm::dvec3(0.0);
    glm::dvec3 f(0.0);
    if (terms.diffuse) f += p.diffuse * (1.0 / kPi);
    if (terms.specular && hasSpecularLobe(p)) {
        double fw = 0;
        const double dv = ggxParts(p, n, v, l, nl, &fw);
        const glm::dvec3 F = p.f0 + (glm::dvec3(p.f90) - p.f0) * fw;
        f += F * dv;
    }
    return f * nl;
}

// ---------------------------------------------------------------------------------------------
// Sampling f cos (for the reference's multiple importance sampling; the raster never samples).
// A mixture: with probability qd a cosine-weighted direction (pdf cos / pi), else a GGX
// half-vector h with pdf D(h) (n.h) reflected about h, whose density in l is
// D(h) (n.h) / (4 (v.h)) (the Jacobian dh/dl = 1 / (4 (v.h)), Walter et al. 2007, eq. 14).
// qd = Y(diffuse) / (Y(diffuse) + Y(F(n.v))): the lobes' rough share of the reflected energy.
// Any qd in (0, 1) keeps the estimator unbiased; 0 or 1 only when a lobe is absent.

// Orthonormal basis (t, b, n) around unit n (Duff et al. 2017, "Building an orthonormal basis,
// revisited").
inline void orthonormalBasis(const glm::dvec3& n, glm::dvec3& t, glm::dvec3& b) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double c = n.x * n.y * a;
    t = {1.0 + sign * n.x * n.x * a, sign * c, -sign * n.x};
    b = {c, sign + n.y * n.y * a, -n.y};
}

inline double diffuseLobeProbability(const ShadingParams& p, double nv, ShadingTerms terms) {
    if (!terms.specular || !hasSpecularLobe(p)) return 1.0;
    if (!terms.diffuse) return 0.0;
    const double fw = pow5(1.0 - std::clamp(nv, 0.0, 1.0));
    const glm::dvec3 F = p.f0 + (glm::dvec3(p.f90) - p.f0) * fw;
    const double yd = luminance(p.diffuse.x, p.diffuse.y, p.diffuse.z), ys = luminance(F.x, F.y, F.z);
    return yd + ys > 0 ? yd / (yd + ys) : 0.5;
}

// Density (solid angle) of brdfSample() producing l.
inline double brdfPdf(const ShadingParams& p, const glm::dvec3& n, const glm::dvec3& v, const glm::dvec3& l,
                      ShadingTerms terms = {}) {
    const double nl = glm::dot(n, l);
    if (nl <= 0.0) return 0.0;
    const double nv = std::max(glm::dot(n, v), kMinCos);
    const double qd = diffuseLobeProbability(p, nv, terms);
    double pdf = qd * nl / kPi;
    if (qd < 1.0) {
        glm::dvec3 h = v + l;
        const double hl = glm::length(h);
        if (hl > 0.0) {
            h /= hl;
            const double nh = std::max(glm::dot(n, h), 0.0), vh = glm::dot(v, h);
            if (vh > 0.0) pdf += (1.0 - qd) * ggxD(nh, p.alpha) * nh / (4.0 * vh);
        }
    }
    return pdf;
}

// A GGX half-vector in the frame (t, b, n) from two uniforms in [0, 1): D(h) (n.h) has CDF
// u = tan^2 theta_h / (alpha^2 + tan^2 theta_h), inverted.
inline glm::dvec3 ggxHalfVector(double alpha, double u1, double u2, const glm::dvec3& t, const glm::dvec3& b,
                                const glm::dvec3& n) {
    const double a2 = alpha * alpha, phi = kTwoPi * u2;
    const double cosH = 1.0 / std::sqrt(1.0 + a2 * u1 / (1.0 - u1));
    const double sinH = std::sqrt(std::max(0.0, 1.0 - cosH * cosH));
    return sinH * std::cos(phi) * t + sinH * std::sin(phi) * b + cosH * n;
}

// A direction l from three uniforms in [0, 1): u0 picks the lobe, (u1, u2) the direction.
// Directions below the horizon of n (possible for the GGX lobe) are returned as they are;
// brdfCos is 0 there.
inline glm::dvec3 brdfSample(const ShadingParams& p, const glm::dvec3& n, const glm::dvec3& v, double u0, double u1,
                             double u2, ShadingTerms terms = {}) {
    glm::dvec3 t, b;
    orthonormalBasis(n, t, b);
    const double nv = std::max(glm::dot(n, v), kMinCos);
    const double phi = kTwoPi * u2;
    if (u0 < diffuseLobeProbability(p, nv, terms)) {
        // Cosine-weighted: r = sqrt(u1) on the disc, projected up (Malley's method).
        const double r = std::sqrt(u1);
        return r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(std::max(0.0, 1.0 - u1)) * n;
    }
    const glm::dvec3 h = ggxHalfVector(p.alpha, u1, u2, t, b, n);
    return 2.0 * glm::dot(v, h) * h - v;
}

}  // namespace envlight
