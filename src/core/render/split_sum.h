// Split-sum specular (Karis 2013, as Filament's libs/ibl): the GGX lobe's integral over the
// environment, integral D Vis F Le (n.l) dl, approximated by the product of
//   prefiltered(r, alpha) = sum_s Le(l_s) (n.l_s) / sum_s (n.l_s),   l_s from GGX half-vectors
//       with n = v = r (the reflection direction): a mip chain of the map, one level per
//       roughness (prefilterEnvironment), and
//   E(n.v, alpha; F0, F90) = F0 A + F90 B,  A = integral D Vis (1 - w) (n.l) dl,
//       B = integral D Vis w (n.l) dl,  w = (1 - v.h)^5: the lobe's directional albedo with
//       Schlick's Fresnel split into its two terms (brdfLut).
// Why: a set of N delta lights shows a mirror or a narrow glossy lobe N separate highlights,
// not the map; whatever N, its specular error stays high where the lobe is narrower than the
// lights' spacing. The raster renderer takes the specular term from here for such lobes and keeps
// the lights for the diffuse term and the shadows (its shadowed/unshadowed light-set specular
// ratio scales this term, RasterOptions::splitSum).
//
// The split of the map (why the lights keep part of the specular). A narrow lobe under the
// sun or a studio lamp needs that source's exact direction and shadow, which a light gives and
// a prefiltered map does not (its mips blur the source, interpolating between levels is wrong
// by orders of magnitude near a peak, and it has no visibility). So the map is split per pixel
// at a luminance threshold T (concentratedThreshold):
//   L_hi = L max(0, 1 - T / Y(L)),   L_lo = L - L_hi = L min(1, T / Y(L))   (same colour),
// and the specular of L = L_hi + L_lo is estimated as
//   sum_i f_spec(l_i) rgb_i h_i V_i   +   prefiltered(L_lo)(r) E(n.v) x V_lo,
// h_i = (sum of Y(L_hi) dOmega over light i's region) / (sum of Y(L) dOmega over it)
// (concentratedFractions), V_i its shadow test, and V_lo = sum_i f_spec rgb_i (1 - h_i) V_i /
// sum_i f_spec rgb_i (1 - h_i): the lights' own estimate of how much of the L_lo lobe is
// shadowed (what the light set would have rendered for L_lo, shadowed over unshadowed). The
// diffuse term stays the lights' (all of L). With h_i = 1 for every light it is the report's
// pure light-set shading; for a uniform map (no pixel above T) the whole lobe is the split sum.
//
// Both are computed on the CPU and uploaded as textures; the estimators below carry their own
// standard errors so that tests can compare them against brute-force integration with derived
// tolerances.
#pragma once

#include <array>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "core/envmap.h"
#include "core/lights/lights.h"

namespace envlight {

// (A, B) on a size x size grid: column i at n.v = (i + 1/2) / size, row j at perceptual
// roughness (j + 1/2) / size (alpha = max(roughness^2, kMinAlpha)). Row-major, 2 floats per
// entry. se: the estimator's standard error per value (same layout).
struct BrdfLut {
    int size = 0;
    std::vector<float> ab;
    std::vector<float> se;
};
BrdfLut computeBrdfLut(int size = 32, int samples = 1024);

// Level k of `levels`: perceptual roughness k / (levels - 1), width max(8, baseWidth >> k),
// height width / 2. Level 0 is the map box-filtered to baseWidth (a mirror); the others are
// GGX-prefiltered with samples x 2^(k-1) half-vector samples per texel (Hammersley; the same
// cost per level, a quarter of the texels), each looked up in the box-filtered source level
// whose texel matches the sample's solid angle (filtered importance sampling, Krivanek and
// Colbert 2008), so that few samples do not alias. A map wider than baseWidth is first
// resampled to it (as smoothPart does); the map must be at least 16 x 8.
struct PrefilteredMap {
    std::vector<EnvMap> levels;
};
PrefilteredMap prefilterEnvironment(const EnvMap& map, int baseWidth = 1024, int levels = 6, int samples = 64);

// The prefiltered radiance in direction r for perceptual roughness `roughness` by brute force:
// every pixel p of the map weighted by D(h_p) (n.l_p) dOmega_p / 4 (the density of l under GGX
// half-vector sampling with n = v = r, times n.l), normalised. The exact reference of
// prefilterEnvironment's levels.
// T = kConcentratedRatio x the map's mean luminance (sum Y dOmega / 4 pi): Markov's inequality
// bounds the solid angle of L_hi by 4 pi / kConcentratedRatio whatever the map, and a sun, a
// lamp or a window (tens to thousands of times the mean) falls in it while sky gradients do not.
// Not higher: what L_lo keeps of a source (a disk of luminance T) is a spike that the sampled
// levels blur, and that error grows with the ratio (split_sum_test.cpp bounds it for 8 on an
// 8192x4096 sky). On bench_scene the choice moves relRMSE only through the one pixel of the
// sun's glint on the chrome ball (`envlight bench render`).
constexpr double kConcentratedRatio = 8.0;
double concentratedThreshold(const EnvMap& map);

// A light's L_hi on the sphere. `extent`: the major semi-axis (radians) of the uniform ellipse
// with the L_hi pixels' covariance (in the gnomonic plane at the light's direction; a uniform
// ellipse of semi-axis A has variance A^2 / 4 along it; a disc of radius a: a), which decides
// which lobes are narrow enough to need more than a point. `points`: the quadrature
// shade.frag's discGgx uses for those, kHiPoints unit directions of equal weight, the centroids
// of cells of equal Y(L_hi) dOmega (hiCells). Why cells, not points mapped onto the ellipse: a
// sun cut into pieces is not a sum of uniform ellipses (a half disc is not an ellipse), and with
// more lights each piece would get its own ellipse error, so a glint could grow darker as N
// grows; cells follow the pixels whatever the
// pieces' shapes, and more lights mean more, smaller cells. All zero without L_hi.
constexpr int kHiPoints = 24;
struct HiLobe {
    float extent = 0.0f;
    std::array<glm::vec3, kHiPoints> points{};
};

// Splits weighted points of a plane (x, y, w > 0) into kHiPoints cells of equal weight: 6 slabs
// of equal weight along x (major), each cut into 4 along y, a point straddling a cut shared
// between the two cells by weight; returns each cell's weighted centroid. Stratified like a
// kd-tree, so the cells are compact where the pixels are dense. Empty input: no cells.
struct WeightedPoint {
    double x = 0, y = 0, w = 0;
};
std::vector<glm::dvec2> hiCells(std::vector<WeightedPoint> pts);

// kHiPoints points of equal weight standing for weighted points of a plane (a light's L_hi
// pixels; the points of several lights' lobes taken together): hiCells' centroids in the
// input's principal frame, stretched about the mean along each principal axis to the input's
// variance there (so the mean and the variance along those axes are exact; the cross moment in
// that frame, 0 for the input, is small for the cells). majorVariance: the input's
// variance along its major axis. No input weight: no points.
struct PlaneQuadrature {
    std::vector<glm::dvec2> points;
    double majorVariance = 0;
};
PlaneQuadrature hiQuadrature(std::vector<WeightedPoint> pts);

// h_i of every light (above), from the map the lights were cut from (their regions' pixels).
// Lights whose region does not lie within the map get 1 and make `consistent` false (the caller
// then falls back to the pure light-set specular). Cost: one pass over the map, then per light
// whose region holds L_hi one pass over that region.
std::vector<float> concentratedFractions(const EnvMap& map, double threshold, const std::vector<Light>& lights,
                                         bool& consistent);
// The same in two steps, for a map that gets many light sets (the viewer's slider): the L_hi
// pixels once (per row, their columns and Y(L_hi); the pass over the map), then per set only the
// regions that hold some. `map` must be the one it was built from.
class ConcentratedPixels {
public:
    ConcentratedPixels() = default;
    ConcentratedPixels(const EnvMap& map, double threshold);
    // radius (optional): per light, sqrt(2) x the Y(L_hi)-weighted RMS angle of its L_hi pixels
    // from its direction (a uniform disk of radius a: a; 0 without L_hi): the penumbra of the
    // concentrated part alone, which a region's whole energy (energyAngularRadii) overstates
    // when the region also holds much dim sky.
    // lobes (optional): per light, its L_hi's extent and points (HiLobe; all zero without L_hi),
    // for its GGX lobe (shade.frag discGgx).
    std::vector<float> fractions(const EnvMap& map, const std::vector<Light>& lights, bool& consistent,
                                 std::vector<float>* radius = nullptr, std::vector<HiLobe>* lobes = nullptr) const;

private:
    std::vector<std::vector<int>> cols_;
    std::vector<std::vector<double>> hiY_;
};

glm::dvec3 prefilteredRadianceBruteForce(const EnvMap& map, const glm::dvec3& r, double roughness);

}  // namespace envlight
