// The ground's unshadowed lights as one table of the view direction (shade.frag's ground table,
// RasterMaterial.maps.y == 2).
//
// Why: on llvmpipe only a loop's trip count removes per-pixel work, and in the viewer's 64-light
// frame most light iterations are lights the ground tiles found unshadowed
// (core/render/ground_tiles.h "lit"). On a flat ground whose vertex normals are its plane's normal n, a light's
// diffuse term n.l E is the same at every ground pixel, and its GGX term depends on the view
// direction v alone. So the sum over a fixed set T of lights (every map the tiles do not skip,
// core/render/ground_tiles.h, less the concentrated loop's) is a function of v, tabulated here
// once per light set; a ground pixel then adds
//
//     table(v) - (the unshadowed terms of the maps it looked up) + (their shadowed terms),
//
// which is the lit maps' sum plus the looked-up maps' shadowed sum, whatever the tile's split of
// T into lit and looked-up maps. The lights' L_hi and L_lo parts (core/render/split_sum.h) are
// kept apart, as the shader needs them.
//
// Parametrisation: hemi-octahedral, over the half of the sphere above the plane (the side the
// camera sees; the shader flips n toward the viewer). With v = (x, y, z) in the frame
// (tangent, bitangent, n): p = (x, y) / (|x| + |y| + z), and the square (s, q) = (p.x + p.y,
// p.x - p.y) in [-1, 1]^2 is the texture's [0, 1]^2: continuous across the horizon, about
// uniform in solid angle. Bilinear between texel centres, clamped at the edges, as a linear
// sampler with clamp-to-edge reads it (lookupGroundLit is that sampler's C++ reference).
#pragma once

#include <array>
#include <map>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "core/envmap.h"
#include "core/render/brdf.h"

namespace envlight {

struct GroundLitLight {
    glm::dvec3 direction{0, 1, 0};  // unit, toward the light
    glm::dvec3 rgb{0.0};            // irradiance at normal incidence
    double hiShare = 0;             // h: L_hi's share of it (RasterLight.rgb.w)
};

struct GroundLitTable {
    int res = 0;
    glm::dvec3 tangent{1, 0, 0}, bitangent{0, 0, 1}, normal{0, 1, 0};  // normal: the camera's side
    // res x res texels (row = q, column = s): the GGX terms times n.l E summed over the set,
    // L_hi's part and L_lo's part.
    EnvMap hi, lo;
    glm::dvec3 irradiance{0.0};  // sum of n.l E over the set's lights above the horizon
};

// Per light direction, its GGX term over the table's texel centres in the two parts that do
// not depend on its intensity (brdf.h ggxParts: a = D V n.l and b = a fw, so that the term is
// (f0 a + (f90 - f0) b) E), for one roughness, normal and resolution: a new set that keeps most
// directions (a viewer slider step: one light split in two, every intensity refit) then costs
// a pass over the texels per new direction and a sum. It holds the last set's directions only.
struct GroundLitCache {
    double alpha = -1;
    glm::dvec3 normal{0.0};
    int res = 0;
    std::map<std::array<double, 3>, std::vector<float>> parts;  // res^2 a, then res^2 b (floats, as the table)
};

// The table of `lights` seen from the side of the plane `normal` points to (unit), for the
// material p (specular false: the furnace tests' Lambert only, the table's GGX parts are 0).
// cache: kept across calls (a table of another roughness, normal or size starts it afresh);
// none: a fresh one.
GroundLitTable buildGroundLitTable(const ShadingParams& p, bool specular, const glm::dvec3& normal,
                                   const std::vector<GroundLitLight>& lights, int res, GroundLitCache* cache = nullptr);

glm::dvec2 groundLitUv(const GroundLitTable& t, const glm::dvec3& v);          // v unit, any side
glm::dvec3 groundLitDirection(const GroundLitTable& t, const glm::dvec2& uv);  // unit, n.v >= 0

// The bilinear lookup of the shader's sampler at view direction v.
void lookupGroundLit(const GroundLitTable& t, const glm::dvec3& v, glm::dvec3* hi, glm::dvec3* lo);

// The exact sums the table holds at v (what a texel centre stores).
void sumGroundLit(const ShadingParams& p, bool specular, const glm::dvec3& normal, const std::vector<GroundLitLight>& lights,
                  const glm::dvec3& v, glm::dvec3* hi, glm::dvec3* lo);

}  // namespace envlight
