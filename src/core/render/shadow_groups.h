// Shadow groups: many lights, fewer shadow maps. Past maxGroups lights, each light takes its
// visibility from the shadow map of a group of lights with nearby directions (the group's
// energy-weighted mean direction, its penumbra widened by the members' spread), while its
// BRDF term stays its own. Why: at 256 lights the maps must drop to 512^2 (64 M texels in all)
// and the taps to one hard tap, and the raster's error *rose* with N; with groups the shadows
// stay those of maxGroups lights (1024^2, soft) however many lights shade, so more lights
// never look worse, and the shadow pass and the per-pixel shadow lookups stop growing with N.
//
// Grouping: k-means on the sphere, each centre its members' luminance-weighted mean direction.
// Deterministic seeding (k-means++ without the dice): the brightest light, then repeatedly the
// light of largest s_i d_i^2 to its nearest seed (ShadowGroupSeeding: s = w, w_i the light's
// luminance, or w^2); then Lloyd iterations. Vulkan-free so that the renderer's grouping is
// testable anywhere.
#pragma once

#include <vector>

#include <glm/vec3.hpp>

#include "core/lights/lights.h"

namespace envlight {

struct ShadowGroup {
    glm::dvec3 direction{0, 1, 0};  // unit, toward the lights: the shadow map's direction
    double angularRadius = 0;       // penumbra: sqrt(sum w (2 angle_i^2 + a_i^2) / sum w)
    std::vector<int> members;       // indices into the lights, ascending
};

// How the seeds are drawn. Energy: s = w, the energy's own spread (sum w angle^2). EnergySquared:
// s = w^2. Why: a light that borrows a shadow angle d off its own moves its shadow edges by
// about d x the blocker's height, a sliver whose squared image error is w^2 x its area, so the
// image's squared error goes as w^2 d. With one hard tap per map (no PCSS over the members'
// spread, gpu::RasterRenderer), Energy seeding put median cut's 1024 lights' whole sun on
// builtin:sky (243 lights, 93 % of the light, a degree across) into one map with one hard
// shadow while 63 maps went to the dim sky: 2.04 % relRMSE against the same lights
// ray-traced, 0.66 % with EnergySquared. Where the sun's maps get PCSS over their members' L_hi
// (the raster's concentrated loop) its spread is rendered, and Energy keeps its pieces in few
// maps, which that loop reads with many taps each.
enum class ShadowGroupSeeding { Energy, EnergySquared };

// radii: each light's own angular radius (energyAngularRadii), or empty for 0. With at most
// maxGroups lights every light is its own group (same direction and radius, in order). Groups
// are ordered by their first member; every light is in exactly one. Throws
// std::logic_error for maxGroups < 1 or radii of the wrong size.
std::vector<ShadowGroup> groupLightsForShadows(const std::vector<Light>& lights, const std::vector<double>& radii,
                                               int maxGroups, ShadowGroupSeeding seeding = ShadowGroupSeeding::Energy);

// Lights taken together as one source (a group's map; the concentrated part of one): the
// weighted mean of their unit directions and its disk-equivalent angular radius. A disk of
// radius r has RMS angle r / sqrt(2) about its centre, so that radius is sqrt(2) x the
// sources' energy RMS angle about the mean: sqrt(sum w (2 angle^2 + r^2) / sum w). Weights
// must be positive (the caller's), the sizes equal and not 0 (std::logic_error).
struct CombinedSource {
    glm::dvec3 direction{0, 1, 0};
    double angularRadius = 0;
};
CombinedSource combineSources(const std::vector<glm::dvec3>& directions, const std::vector<double>& weights,
                              const std::vector<double>& radii);

// Default number of shadow maps: the light count up to which each light keeps its own map.
constexpr int kDefaultShadowGroups = 64;

}  // namespace envlight
