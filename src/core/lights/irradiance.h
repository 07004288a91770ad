// Quality metric of a light set: the error of the diffuse irradiance it predicts.
//
// For K normals n_k (spherical Fibonacci, deterministic) the map's irradiance is
//     E_map(n) = sum over pixels of rgb * dOmega * max(0, n . w_pixel)
// (w_pixel: the pixel centre's direction; dOmega: the same weighting as the lights), and the
// lights' is E_l(n) = sum over lights of rgb * max(0, n . direction). With Y = luminance():
//     relRms = sqrt(mean_k (Y_l - Y_m)^2) / sqrt(mean_k Y_m^2)
//     maxRel = max_k |Y_l - Y_m| / max_k Y_m        (normalised by the peak, not per normal: the
//                                                    dark side of a sky map has Y_m near 0)
//     bias   = mean_k (Y_l - Y_m) / mean_k Y_m
//     relRmsRgb[c]: relRms of channel c alone.
// A light set that conserves energy has bias ~ 0 whatever its quality: the mean of
// max(0, n . w) over uniformly spread n is 1/4 for every w, so mean E = total / 4 for both;
// bias therefore checks the normals' quadrature and energy conservation, relRms/maxRel the fit.
//
// Cost is K * (non-zero pixels). Above maxExactPixels (default 2^20) the map is first reduced
// to f x f pixel blocks (f the smallest that fits), each block becoming one source with
//     rgb = sum of rgb * dOmega (energy preserved exactly)
//     direction vector m = sum L dOmega w / sum L dOmega (luminance-weighted, NOT normalised)
// Why not normalised: for every normal that sees the whole block (n . w > 0 on all its pixels)
// sum L dOmega (n . w) = (sum L dOmega) (n . m) exactly, so luminance is exact there; error
// arises only from blocks the terminator n . w = 0 crosses (O(delta) of such a block's energy,
// delta = block angular size, and O(delta) of the blocks) -> O(delta^2) relative for smooth
// maps, O(delta) at worst (energy concentrated on the terminator), plus O(delta) times the
// colour variation inside a block for the per-channel numbers. exact = true skips it.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "core/envmap.h"
#include "core/lights/lights.h"
#include "core/lights/sat.h"

namespace envlight {

struct IrradianceOptions {
    int normals = 4096;
    Weighting weighting = Weighting::Exact;  // must match the SAT the lights came from
    int64_t maxExactPixels = int64_t(1) << 20;
    bool exact = false;  // always the full-resolution sum
    int threads = 0;     // 0: hardware concurrency
};

struct IrradianceError {
    double relRms = 0;
    double maxRel = 0;
    double bias = 0;
    double relRmsRgb[3] = {0, 0, 0};
    int normals = 0;
    int blockSize = 1;  // > 1: the block-reduced map was used
    // "irradiance rel-RMS 0.0123, max 0.045, bias -1.2e-05 (4096 normals)"
    std::string summary() const;
};

// Metric names, for tables and the CLI.
inline constexpr const char* kIrradianceRelRmsName = "irradiance rel-RMS";
inline constexpr const char* kIrradianceMaxName = "max";
inline constexpr const char* kIrradianceBiasName = "bias";

// K unit vectors, spherical Fibonacci about +Y: y_k = 1 - (2k+1)/K, azimuth k * golden angle.
std::vector<glm::dvec3> sphericalFibonacci(int count);

// The expensive half, computed once per map; evaluate() is then O(K * lights).
class IrradianceReference {
public:
    explicit IrradianceReference(const EnvMap& map, const IrradianceOptions& options = {});
    // The same at the given unit normals (options.normals unused), e.g. a refit's own set.
    IrradianceReference(const EnvMap& map, std::vector<glm::dvec3> normals, const IrradianceOptions& options);
    const std::vector<glm::dvec3>& normals() const { return normals_; }
    const std::vector<std::array<double, 3>>& irradiance() const { return irradiance_; }  // E_map rgb
    int blockSize() const { return blockSize_; }
    IrradianceError evaluate(const std::vector<Light>& lights) const;

private:
    std::vector<glm::dvec3> normals_;
    std::vector<std::array<double, 3>> irradiance_;
    int blockSize_ = 1;
};

// E_l(n) for each normal.
std::vector<std::array<double, 3>> lightsIrradiance(const std::vector<Light>& lights,
                                                    const std::vector<glm::dvec3>& normals);

// One-shot convenience: IrradianceReference(map, options).evaluate(lights).
IrradianceError irradianceError(const EnvMap& map, const std::vector<Light>& lights,
                                const IrradianceOptions& options = {});

}  // namespace envlight
