// Importance sampling of an environment map: a piecewise-constant 2D distribution over its
// pixels (pbrt's ImageInfiniteLight / PiecewiseConstant2D), marginal over rows, conditional
// over the columns of a row.
//
// Derivation. The map is read as piecewise constant: radiance L(w) = L_p for every w inside
// pixel p (the same reading as the lights, whose rgb is sum L_p dOmega_p). Pixel p is chosen
// with probability
//     P(p) = Y_p dOmega_p / T,    T = sum_p Y_p dOmega_p      (Y = luminance, dOmega exact, frame.h)
// and then a direction uniformly in solid angle inside the pixel: the pixel is the spherical
// rectangle phi in [2 pi u / W, 2 pi (u+1) / W], cos theta in [cos(pi (v+1) / H), cos(pi v / H)],
// and dOmega = dphi d(cos theta), so phi and cos theta uniform in their ranges is exactly
// uniform in solid angle. The density in solid angle is therefore
//     pdf(w) = P(p) / dOmega_p = Y_p / T,
// so for a grey map L / pdf = T is constant: the estimator's variance then comes only from the
// BRDF and the visibility. Every pixel with non-zero radiance has Y_p > 0 (the Rec. 709
// weights are positive and the loaders repair negatives), so the estimator is unbiased.
//
// Two uniforms drive one sample (u1 picks the row, u2 the column); the remainders of the
// inversions, (u1 T - C_row(v)) / rowSum(v) and the same for the column, are uniform in [0, 1)
// given the pixel and place the direction inside it, so a stratified 2D point set stays
// stratified on the sphere.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "core/envmap.h"

namespace envlight {

struct EnvSample {
    glm::dvec3 direction{0, 1, 0};  // unit, toward the environment
    glm::dvec3 radiance{0.0};       // L of the chosen pixel
    double pdf = 0;                 // solid-angle density of direction; 0: nothing to sample
    int u = 0, v = 0;               // the pixel
};

class EnvSampler {
public:
    explicit EnvSampler(const EnvMap& map);

    // u1, u2 in [0, 1).
    EnvSample sample(double u1, double u2) const;
    // Solid-angle density of sampling direction d (unit or not): Y / T of the pixel d falls in.
    double pdf(const glm::dvec3& d) const;
    // The map's radiance in direction d (nearest pixel: the piecewise-constant reading).
    glm::dvec3 radiance(const glm::dvec3& d) const;
    // radiance(d) and pdf(d) with one pixel lookup.
    glm::dvec3 radianceAndPdf(const glm::dvec3& d, double& pdf) const;
    // The pixel direction d falls in.
    void pixelOf(const glm::dvec3& d, int& u, int& v) const;

    // T = sum Y dOmega (exact pixel solid angles). 0 for a black map.
    double total() const { return total_; }
    const EnvMap& map() const { return map_; }

private:
    const EnvMap& map_;
    int width_, height_;
    double total_ = 0;
    std::vector<double> rowCdf_;   // H + 1 entries, unnormalised: rowCdf_[v] = sum of rows < v
    std::vector<double> colCdf_;   // H * (W + 1), unnormalised per row
    std::vector<double> cosEdge_;  // H + 1: cos(pi v / H)
};

}  // namespace envlight
