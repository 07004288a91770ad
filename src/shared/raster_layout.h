// Shared by C++ and GLSL: the raster renderer's frame constants, lights and push constants
// (src/gpu/raster/raster.cpp; shaders/shade.frag, shadow.vert, background.frag).
#ifndef ENVLIGHT_RASTER_LAYOUT_H
#define ENVLIGHT_RASTER_LAYOUT_H

// RasterFrame.counts.w flags
#define RASTER_FLAG_SOFT 1u       // PCSS soft shadows (else one bilinear 2x2 PCF tap per light)
#define RASTER_FLAG_NO_SHADOW 2u  // lights are unoccluded (the furnace tests)
#define RASTER_FLAG_NO_SPECULAR 4u

// Hard cap on taps per light per pixel (blocker search + filter); the host lowers it for many
// lights (raster.cpp: tap budget).
#define RASTER_MAX_TAPS 32

// Most shadow maps that get the concentrated part's PCSS and L_hi discs in the hard pipeline
// (RasterFrame.concentrated): at 256 lights in 64 shadow groups the builtin sky's sun spans 4.
#define RASTER_MAX_CONCENTRATED 7u

// Points of a light's L_hi for narrow lobes (shade.frag discGgx; core/scene/split_sum.h HiLobe).
#define RASTER_HI_POINTS 24

// Pixels per side of the ground's screen tiles (core/scene/ground_tiles.h: kGroundTile).
#define RASTER_GROUND_TILE 16u

#ifdef __cplusplus
#include <cstddef>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>
namespace envlight::gpu {
using mat4 = glm::mat4;
using vec4 = glm::vec4;
using uvec4 = glm::uvec4;
#endif

// Uniform block (std140: only vec4 / mat4 members and vec4 arrays, so std140 == C++ layout).
struct RasterFrame {
    mat4 viewProj;   // world -> clip (reversed Z: near -> 1, far -> 0)
    vec4 eye;        // xyz: camera position
    vec4 camRight;   // xyz: right * tan(fov/2) * aspect   (the reference's camera ray, reference.cpp)
    vec4 camUp;      // xyz: up * tan(fov/2)
    vec4 camForward; // xyz: unit view direction
    vec4 viewport;   // width, height, 1/width, 1/height
    uvec4 counts;    // x: shadow maps (RasterShadow records), y: blocker-search taps, z: filter taps, w: RASTER_FLAG_*
    vec4 splitSum;   // split-sum specular (shade.frag): x: prefiltered levels - 1 (LOD = roughness x),
                     // 0 = off; z: the lights' spacing sqrt(4 pi / N) rad; weight
                     // t = clamp(w - y alpha / z)
    uvec4 concentrated[2];  // hard pipeline: [0].x maps (at most RASTER_MAX_CONCENTRATED) whose
                            // lights carry the map's concentrated part, softened by PCSS with
                            // counts.y blocker-search taps and their kernel (sunKernel); then
                            // their indices, at flat positions 1, 2, ...
                            // ([k / 4][k % 4]; core/scene/split_sum.h, shade.frag)
    vec4 shadow;     // x: shadow map resolution, y: max blocker-search / filter radius (texels),
                     // z: slope bias (x the receiver's depth slope per texel), w: 1 / resolution
    vec4 sunShadow;  // the same x, y, w for the sun maps (records past counts.x: gpu/raster_impl.h)
    // Unit-disk tap positions (Vogel / sunflower: even for any count): xy the k-th of the
    // blocker search's counts.y points, zw the k-th of the filter's counts.z points. Computed
    // once on the host so the shader spends no sqrt/sin/cos per tap.
    vec4 taps[RASTER_MAX_TAPS];
    // The ground's table (core/scene/ground_lit.h; its draw has RasterMaterial.maps.y == 2):
    // [0], [1], [2] xyz its frame (tangent, bitangent, the normal on the camera's side), [3] rgb
    // the sum of n.l E over its lights; [0].w the first of the ground's hard-lookup records
    // (shade.frag groundVisibility, gpu/raster.cpp prepareGroundRecords).
    vec4 ground[4];
    // Per sun map s (record counts.x + s: layer s of the sun array, or the ordinary map standing
    // in, whose layer is its own): its PCSS filter kernel, RASTER_HI_POINTS points of equal
    // weight of its lights' L_hi, two per vec4 (point k of map s at [(s * RASTER_HI_POINTS + k) /
    // 2], xy for even k): the map uv a blocker one unit of depth above the receiver moves by
    // toward each point (gpu/raster_shadows.cpp appendSunKernel). shade.frag scales it by the
    // receiver's depth below the blockers.
    vec4 sunKernel[RASTER_MAX_CONCENTRATED * RASTER_HI_POINTS / 2];
};

// The shading pass reads the light records, the shadow records and the map lists as uniform
// texel buffers of 32-bit unsigned texels (uvec4 per record field, floats as their bits:
// gpu/resources.h createTexelBuffer says why): record r's field f is texel r * stride + f.
#define RASTER_LIGHT_TEXELS (2 + RASTER_HI_POINTS)
#define RASTER_SHADOW_TEXELS 7

// One directional light (RASTER_LIGHT_TEXELS texels): its BRDF term. Lights are stored group by group (RasterShadow.range).
struct RasterLight {
    vec4 direction;  // xyz: unit, toward the light
    vec4 rgb;        // xyz: irradiance at normal incidence; w: h, L_hi's share of it (core/scene/split_sum.h)
    // L_hi for narrow GGX lobes (shade.frag discGgx; core/scene/split_sum.h HiLobe points): xyz
    // unit directions of equal weight, the centroids of equal-energy cells of its pixels; all
    // the light's direction without L_hi
    vec4 hiPoints[RASTER_HI_POINTS];
};

// One shadow map (layer = index) and the lights that take their visibility from it: one light,
// or a group of lights with nearby directions (core/scene/shadow_groups.h); RASTER_SHADOW_TEXELS
// texels.
struct RasterShadow {
    vec4 clipRow0;   // world -> light clip x in [-1, 1] (map u = x / 2 + 1/2) ...
    vec4 clipRow1;   // ... y (map v) ...
    vec4 clipRow2;   // ... and depth z in [0, 1], 0 nearest the light (an orthographic map)
    vec4 direction;  // xyz: unit, the map's direction (toward the light(s)); w: constant depth
                     // bias (half a texel, in depth units)
    vec4 penumbra;   // x: depth range x tan(angular radius): world penumbra radius per unit of
                     // depth difference (0: a point, hard); y: the least depth of anything drawn
                     // into the map (PCSS's blocker search starts there)
    vec4 texel;      // x, y: world size of one texel along u, v; z, w: receiver slope factors:
                     // depth per texel step = dot(n_g, clipRowK.xyz) * texel.z|w / (n_g . l)
    uvec4 range;     // x: first light, y: number of lights (consecutive in the light array),
                     // z: the map's layer in its array (the sun array for the records past the
                     // maps, RasterFrame.concentrated)
};

// Push constants of the shading pass: the material of the current draw, and where its list of
// shadow maps starts in the map-list buffer (shade.frag's MapLists; core/scene/ground_tiles.h):
// a block of x: lookup maps, y: lit maps, z: how many of the lookups (the first) get PCSS (soft
// frames; gpu/raster.cpp uploadMapLists), then their indices.
struct RasterMaterial {
    vec4 baseColorRoughness;  // rgb: baseColor, a: perceptual roughness
    vec4 metallic;            // x: metallic, y: specular weight (Material::specular; 0 + metallic 0: Lambert),
                              // z: L_hi points (shade.frag addLightTerms; 0: the light's direction)
    uvec4 maps;               // x: first block; y: 1 = one block per 16x16 tile (the ground), row-major
                              // with z tiles per row, 2 = the same with the ground's table for its
                              // lit maps (RasterFrame.ground); w: entries per block
};

#ifdef __cplusplus
static_assert(sizeof(RasterFrame) == 304 + 16 * RASTER_MAX_TAPS + 8 * RASTER_MAX_CONCENTRATED * RASTER_HI_POINTS, "RasterFrame layout");
static_assert(sizeof(RasterLight) == 16 * RASTER_LIGHT_TEXELS, "RasterLight layout");
static_assert(offsetof(RasterLight, rgb) == 16 && offsetof(RasterLight, hiPoints) == 32, "RasterLight texels");
static_assert(sizeof(RasterShadow) == 16 * RASTER_SHADOW_TEXELS, "RasterShadow layout");
static_assert(offsetof(RasterShadow, direction) == 48 && offsetof(RasterShadow, penumbra) == 64 &&
                  offsetof(RasterShadow, texel) == 80 && offsetof(RasterShadow, range) == 96,
              "RasterShadow texels");
static_assert(sizeof(RasterMaterial) == 48, "RasterMaterial layout");
}  // namespace envlight::gpu
#endif
#endif
