// Each region of a partition becomes one directional light.
//
// Units: rgb is sum over the region of rgb * dOmega, i.e. the irradiance the region delivers to
// a surface facing it, in map units (W/m^2 if the map is W/(m^2 sr); lux-like if the map is in
// cd/m^2). Summed over a tiling set of regions it is the map's integral, whatever N.
//
// Direction (unit, TOWARD the light, frame.h):
//  Centroid::Sphere (default): normalize(sum L * d) from SAT_LX/LY/LZ, the direction of the
//   region's energy-weighted mean vector. It is seam-safe (two pixels either side of phi = 0
//   average to phi = 0), unlike the report's mean of (theta, phi).
//   Fallbacks: if |sum L d| is indistinguishable from 0 (below 1e-9 * E or below the tables'
//   rounding bound: a region covering the whole sphere of a constant map) the direction of the
//   energy-weighted (theta, phi) mean is used; for zero energy, the region's geometric centre
//   (theta, phi) = (pi*(y0+y1)/(2H), pi*(x0+x1)/W).
//  Centroid::ThetaPhi: the report's (theta_c, phi_c) = (sum L theta / sum L, sum L phi / sum L)
//   from SAT_LTHETA/SAT_LPHI; zero energy: the geometric centre.
// theta, phi are those of `direction` (thetaPhiFromDirection; phi in [0, 2*pi)); the bounds are the region's
// pixel edges: thetaMin = pi*y0/H, thetaMax = pi*y1/H, phiMin = 2pi*x0/W, phiMax = 2pi*x1/W.
#pragma once

#include <glm/vec3.hpp>
#include <vector>

#include "core/lights/cuts.h"
#include "core/envmap.h"
#include "core/lights/sat.h"

namespace envlight {

struct Light {
    glm::dvec3 direction{0, 1, 0};  // unit, TOWARD the light, frame of frame.h
    double rgb[3] = {0, 0, 0};      // sum of RGB radiance x dOmega over the region
    double luminance = 0;           // sum of L = Y(rgb) dOmega over the region (= Y(rgb))
    double solidAngle = 0;          // sum of the pixels' dOmega (the weighting's, see sat.h)
    Box region;
    double theta = 0, phi = 0;      // of direction
    double thetaMin = 0, thetaMax = 0, phiMin = 0, phiMax = 0;
};

// O(1) per light from a SAT with kLightChannels, plus SAT_LTHETA/SAT_LPHI (kAllChannels
// has all of them). Throws std::logic_error if a needed channel is missing.
std::vector<Light> computeLights(const SummedAreaTable& sat, const std::vector<Box>& regions,
                                 Centroid centroid = Centroid::Sphere);

// The same lights by brute force: per-pixel weights (pixelWeights of sat.h) summed in long
// double over each region's pixels, one pass over the map when the regions tile it. The
// exactness reference for computeLights (and for any GPU path).
std::vector<Light> computeLightsBruteForce(const EnvMap& map, const std::vector<Box>& regions,
                                           Centroid centroid = Centroid::Sphere,
                                           Weighting weighting = Weighting::Exact);

// sum over all pixels of rgb * dOmega (long double accumulation): what the lights must add to.
void mapIntegral(const EnvMap& map, Weighting weighting, double rgb[3]);

}  // namespace envlight
