// The raster renderer's shadow geometry and budgets, Vulkan-free so they are testable on any
// machine: how each light's orthographic shadow map is fitted to the scene, how wide a light's
// penumbra is, how many shadow texels and PCF taps a frame may spend.
#pragma once

#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "core/envmap.h"
#include "core/lights/light_size.h"
#include "core/lights/lights.h"
#include "core/scene/scene.h"

namespace envlight {

// Orthographic shadow frustum of a directional light, fitted to two axis-aligned boxes: the
// corners of `area` projected on the light's (u, v) plane give the map's rectangle (tight, not
// the bounding sphere's square: a low light gets a long thin rectangle of texels), the corners of
// `depth` along the light the depth range. Boxes are padded by 1e-4 of their diagonal so
// geometry on their faces is never clipped.
struct ShadowFit {
    glm::dmat4 clip{1.0};      // world -> light clip: x, y in [-1, 1], z in [0, 1], z = 0 nearest the light
    glm::dvec3 axisU{1, 0, 0}, axisV{0, 1, 0};  // unit, perpendicular to the light direction
    double extentU = 0, extentV = 0;            // world size the map covers along axisU, axisV
    double depthRange = 0;                      // world length of z in [0, 1]
    // z of the (padded) `area` box's corner nearest the light: no part of `area` lies nearer.
    // Where only area's meshes are drawn into the map (the ground left out), PCSS's blocker
    // search starts here (shade.frag visibility).
    double areaNearDepth = 0;
};
struct Aabb {
    glm::dvec3 lo{0.0}, hi{0.0};
};
// areaPad widens the rectangle by that many world units on every side: a soft shadow's penumbra
// reaches (blocker-receiver distance) x tan(a) beyond the occluder's projection (penumbraPad()).
ShadowFit fitShadow(const glm::dvec3& towardLight, const Aabb& area, const Aabb& depth, double areaPad = 0);
// The pad for a light of angular radius a: diag(area) tan(min(a, kMaxPenumbraAngle)), the
// penumbra of a blocker as far from its receiver as the casters' box is wide. (Longer shadows,
// under low and wide lights, lose the outer part of their penumbra at the tip.)
double penumbraPad(const Aabb& area, double angularRadius);

// The boxes to fit to. depth: the whole scene (every caster and receiver must lie within the
// depth range). area: the whole scene except its largest flat mesh (a ground plane), if there is
// more than one mesh. Why that is exact: an orthographic map sends an occluder and every point
// it shadows to the same (u, v), so a shadowed receiver always lies within the projection of the
// meshes of its (receiver, occluder) pair; a flat mesh cannot shadow itself, so at most one of
// the pair is the excluded mesh, and the other one is inside `area`. Receivers outside the
// rectangle are therefore unshadowed, and a large ground no longer dilutes the texels.
//
// ground: that excluded mesh (index into scene.meshes; -1: none). groundSide: when every other
// mesh lies on one side of its plane (within 1e-6 of the scene's extent), (n, d) with n the unit
// normal toward that side and n.p + d >= 0 there; else (0, 0, 0, 0). A light with n.l > 0 then
// never finds the ground between a receiver and itself: a receiver above the plane looks away
// from it, one on it cannot be shadowed by its own plane. So the ground need not be drawn into
// that light's map, which on llvmpipe is most of a map's depth traffic (it covers the map).
struct ShadowBounds {
    Aabb area, depth;
    int ground = -1;
    glm::dvec4 groundSide{0.0};
};
ShadowBounds shadowBounds(const Scene& scene);
// True when the ground cannot shadow anything from direction l (toward the light): n.l > 0.
bool groundCannotOcclude(const ShadowBounds& bounds, const glm::dvec3& towardLight);
// A mesh whose vertices all lie within 1e-6 of its extent from one plane; plane (optional):
// that plane's unit normal and a point on it.
bool isFlatMesh(const Mesh& mesh, glm::dvec3* normal = nullptr, glm::dvec3* origin = nullptr);

// Penumbra sizes beyond this are clamped: PCSS assumes a small source (penumbra proportional to
// tan a), and at 40 degrees and more the shadow is a faint gradient anyway.
constexpr double kMaxPenumbraAngle = 0.7;

// Default shadow map resolution for n lights: at most 64 M texels (128 MiB of 16-bit depth) in
// all, per map a multiple of 128 in [256, 1024]: 1024 up to 64 lights, 512 at 256, 256 from
// 1024 on. Chosen against the Monte Carlo reference (`envlight bench render`): smaller maps
// raise the error visibly at 64 and 256 lights, while larger ones gain nothing once the light
// set's own error dominates and cost soft-shadow time (PCSS taps are memory-bound on lavapipe).
int autoShadowResolution(int lights);

// The widest PCSS blocker search and filter radius, in texels of a map res texels wide (shade.frag
// visibility; also how far beyond its footprint a lookup may read, core/render/ground_tiles.h):
// 1/16 of the map, at least 4. Beyond, the few taps are too sparse to find thin blockers.
// Against `bench render --soft`'s reference 1/16 is as close as 1/8 or closer on both scenes,
// and faster (fewer ground tiles within reach of a caster); 1/32 is no closer than 1/16.
inline double pcssSearchCapTexels(int res) { return res / 16.0 > 4.0 ? res / 16.0 : 4.0; }

// Taps per light per pixel for soft shadows. llvmpipe stops a loop after 65535 iterations (per
// loop in Mesa 22.3; the budget below also holds where a driver counts all of an invocation's
// iterations together), and the shading cost is lights x taps per pixel, so:
//   taps = min(RASTER_MAX_TAPS, tapBudget / lights, 60000 / lights - 1)
//   soft = taps >= 8: blocker = max(2, taps / 4), filter = taps - blocker
//   else one bilinear 2x2 PCF tap per light: at that many lights (> 128 with the default
//   budget) each region is small and the lights' overlapping hard shadows already form the
//   penumbra: against the reference, 2 + 2 soft taps at 256 lights are hardly closer than hard
//   ones for twice the shading time, while 4 + 12 at 64 lights are clearly closer.
struct TapCounts {
    int blocker = 0, filter = 0;
    bool soft = false;
};
TapCounts tapsFor(int lights, int tapBudget);
constexpr int kDefaultTapBudget = 1024;

// With soft shadows, a shadow map whose lights carry less than this share of the light gets one
// PCF tap instead of PCSS (gpu::RasterOptions::pcssMinShare). Such a shadow is at most that
// deep, so its penumbra's shape hardly shows, while PCSS's reach makes most ground tiles look it
// up. On builtin:sky at 64 lights most of the dim sky's maps fall under 0.2 % and the shading
// pass gets much cheaper for a slightly higher error, a net gain on `bench render --soft`'s own
// measure (Monte Carlo's time at equal error); at 16 lights no map is that faint. A larger share
// starts to cost error at 16 lights for nothing more at 64.
constexpr double kDefaultPcssMinShare = 0.002;

}  // namespace envlight
