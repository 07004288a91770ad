// Shared by C++ and GLSL: the raster renderer's frame constants, lights and push constants
// (src/gpu/raster/raster.cpp; shaders/shade.frag and its shade_*.glsl, shadow.vert, background.frag).
#ifndef ENVLIGHT_RASTER_LAYOUT_H
#define ENVLIGHT_RASTER_LAYOUT_H

// RasterFrame.counts.flags
#define RASTER_FLAG_SOFT 1u       // PCSS soft shadows (else one bilinear 2x2 PCF tap per light)
#define RASTER_FLAG_NO_SHADOW 2u  // lights are unoccluded (the furnace tests)
#define RASTER_FLAG_NO_SPECULAR 4u

// Hard cap on taps per light per pixel (blocker search + filter); the host lowers it for many
// lights (raster.cpp: tap budget).
#define RASTER_MAX_TAPS 32

// Most shadow maps that get the concentrated part's PCSS and L_hi discs in the hard pipeline
// (RasterFrame.concentrated): at 256 lights in 64 shadow groups the builtin sky's sun spans 4.
#define RASTER_MAX_CONCENTRATED 7u

// Points of a light's L_hi for narrow lobes (shade.frag discGgx; core/render/split_sum.h HiLobe).
#define RASTER_HI_POINTS 24

// Pixels per side of the ground's screen tiles (core/render/ground_tiles.h: kGroundTile).
#define RASTER_GROUND_TILE 16u

// RasterFrame.splitSum's weight of L_lo's split-sum specular, t = clamp(RASTER_SPLIT_SUM_OFFSET -
// RASTER_SPLIT_SUM_SLOPE alpha / spacing) (shade_split_sum.glsl splitSumWeight): 1 while the lobe
// (about 2 alpha wide around the mirror direction) is at most half the lights' spacing, 0 from a
// lobe as wide as the spacing on.
#define RASTER_SPLIT_SUM_SLOPE 4.0
#define RASTER_SPLIT_SUM_OFFSET 2.0

// RasterFrame.concentrated read as one list of uints, entry e at [e / 4][e % 4]: the count, then
// the maps.
#define RASTER_CONCENTRATED_COUNT 0u
#define RASTER_CONCENTRATED_FIRST 1u

// RasterMaterial.maps.y: how the draw finds its block of the map lists.
#define RASTER_MAPS_ONE_BLOCK 0u     // block maps.x for every pixel
#define RASTER_MAPS_TILES 1u         // one block per ground tile, from maps.x on (the ground)
#define RASTER_MAPS_TILES_TABLE 2u   // the same, the lit maps from the ground's table (RasterFrame.ground)

#ifdef __cplusplus
#include <cstddef>
#include <cstdint>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
namespace envlight::gpu {
using uint = uint32_t;
using mat4 = glm::mat4;
using vec2 = glm::vec2;
using vec3 = glm::vec3;
using vec4 = glm::vec4;
using uvec4 = glm::uvec4;
#endif

// RasterFrame's parts. std140 packs four scalars, or a vec3 and a scalar, into one vec4 slot just
// as C++ does, and every part is a whole number of slots.
struct RasterCounts {
    uint shadowMaps;   // the ordinary maps' RasterShadow records (the sun maps' follow them)
    uint blockerTaps;  // PCSS blocker-search taps
    uint filterTaps;   // PCSS filter taps (< 2: one hard tap)
    uint flags;        // RASTER_FLAG_*
};

// One shadow array's scale: RasterFrame.shadow for the ordinary maps, .sunShadow for the sun maps.
struct RasterShadowScale {
    float resolution;  // texels per side
    float searchCap;   // the largest blocker-search / filter radius, in texels
    float slopeBias;   // x the receiver's depth slope per texel (shade.frag reads .shadow's alone)
    float texelUv;     // 1 / resolution
};

// Split-sum specular (shade_split_sum.glsl).
struct RasterSplitSum {
    float maxLod;        // prefiltered levels - 1 (LOD = roughness x maxLod); 0: off
    float weightSlope;   // RASTER_SPLIT_SUM_SLOPE
    float lightSpacing;  // the lights' spacing sqrt(4 pi / N), rad
    float weightOffset;  // RASTER_SPLIT_SUM_OFFSET
};

// Unit-disk tap positions (Vogel / sunflower: even for any count) of one index k.
struct RasterTap {
    vec2 search;  // the k-th of the blocker search's counts.blockerTaps points
    vec2 pcf;     // the k-th of the filter's counts.filterTaps points
};

// The ground's table (core/render/ground_lit.h; its draw has RasterMaterial.maps.y ==
// RASTER_MAPS_TILES_TABLE), and where its hard-lookup records start.
struct RasterGround {
    vec3 tangent;      // the table's frame: tangent, bitangent and the normal on the camera's side
    float firstRecord; // the first of the ground's hard-lookup records (shade_ground.glsl
                       // groundVisibility, gpu/raster/raster_ground.cpp prepareGroundRecords)
    vec3 bitangent;
    float unused1;
    vec3 normal;
    float unused2;
    vec3 irradiance;   // the sum of n.l E over its lights
    float unused3;
};

// Uniform block (std140; every member a whole number of vec4 slots, so std140 == C++ layout).
struct RasterFrame {
    mat4 viewProj;   // world -> clip (reversed Z: near -> 1, far -> 0)
    vec4 eye;        // xyz: camera position
    vec4 camRight;   // xyz: right * tan(fov/2) * aspect   (the reference's camera ray, reference.cpp)
    vec4 camUp;      // xyz: up * tan(fov/2)
    vec4 camForward; // xyz: unit view direction
    vec2 viewportSize;     // width, height
    vec2 viewportInvSize;  // 1/width, 1/height
    RasterCounts counts;
    RasterSplitSum splitSum;
    uvec4 concentrated[2];  // hard pipeline: the maps (at most RASTER_MAX_CONCENTRATED) whose
                            // lights carry the map's concentrated part, softened by PCSS with
                            // counts.blockerTaps taps and their kernel (sunKernel): their count
                            // and their indices, as entries RASTER_CONCENTRATED_COUNT and
                            // RASTER_CONCENTRATED_FIRST + s (core/render/split_sum.h, shade.frag)
    RasterShadowScale shadow;     // the ordinary maps
    RasterShadowScale sunShadow;  // the sun maps (records past counts.shadowMaps: gpu/raster/raster_impl.h)
    // Computed once on the host so the shader spends no sqrt/sin/cos per tap.
    RasterTap taps[RASTER_MAX_TAPS];
    RasterGround ground;
    // Per sun map s (record counts.shadowMaps + s: layer s of the sun array, or the ordinary map
    // standing in, whose layer is its own): its PCSS filter kernel, RASTER_HI_POINTS points of
    // equal weight of its lights' L_hi, two per vec4 (point k of map s at [(s * RASTER_HI_POINTS
    // + k) / 2], xy for even k): the map uv a blocker one unit of depth above the receiver moves
    // by toward each point (gpu/raster/raster_shadows.cpp appendSunKernel). shade.frag scales it by the
    // receiver's depth below the blockers.
    vec4 sunKernel[RASTER_MAX_CONCENTRATED * RASTER_HI_POINTS / 2];
};

// The shading pass reads the light records, the shadow records and the map lists as uniform
// texel buffers of 32-bit unsigned texels (uvec4 per record field, floats as their bits:
// gpu/vk/resources.h createTexelBuffer says why): record r's field f is texel r * stride + f.
#define RASTER_LIGHT_TEXELS (2 + RASTER_HI_POINTS)
#define RASTER_SHADOW_TEXELS 7

// One directional light (RASTER_LIGHT_TEXELS texels): its BRDF term. Lights are stored group by group (RasterShadow.range).
struct RasterLight {
    vec4 direction;  // xyz: unit, toward the light
    vec4 rgb;        // xyz: irradiance at normal incidence; w: h, L_hi's share of it (core/render/split_sum.h)
    // L_hi for narrow GGX lobes (shade.frag discGgx; core/render/split_sum.h HiLobe points): xyz
    // unit directions of equal weight, the centroids of equal-energy cells of its pixels; all
    // the light's direction without L_hi
    vec4 hiPoints[RASTER_HI_POINTS];
};

// One shadow map (layer = index) and the lights that take their visibility from it: one light,
// or a group of lights with nearby directions (core/render/shadow_groups.h); RASTER_SHADOW_TEXELS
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
// shadow maps starts in the map-list buffer (shade.frag's MapLists; core/render/ground_tiles.h):
// a block of x: lookup maps, y: lit maps, z: how many of the lookups (the first) get PCSS (soft
// frames; gpu/raster/raster_ground.cpp uploadMapLists), then their indices.
struct RasterMaterial {
    vec4 baseColorRoughness;  // rgb: baseColor, a: perceptual roughness
    vec4 metallic;            // x: metallic, y: specular weight (Material::specular; 0 + metallic 0: Lambert),
                              // z: L_hi points (shade.frag addLightTerms; 0: the light's direction)
    uvec4 maps;               // x: first block; y: RASTER_MAPS_* (the tiles: 16x16, row-major with z
                              // tiles per row); w: entries per block
};

#ifdef __cplusplus
static_assert(sizeof(RasterCounts) == 16 && sizeof(RasterShadowScale) == 16 && sizeof(RasterSplitSum) == 16 &&
                  sizeof(RasterTap) == 16 && sizeof(RasterGround) == 64,
              "RasterFrame's parts fill whole vec4 slots");
static_assert(offsetof(RasterGround, firstRecord) == 12 && offsetof(RasterGround, bitangent) == 16 &&
                  offsetof(RasterFrame, counts) == 144 && offsetof(RasterFrame, taps) == 240,
              "RasterFrame as std140 lays it out");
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
