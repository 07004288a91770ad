#version 460
#extension GL_GOOGLE_include_directive : require
#include "raster_layout.h"
// Shading pass: Lambert + GGX (core/render/brdf.h, term by term) summed over every light, each
// attenuated by its shadow map, the maps taken from the draw's lists (MapLists): off the ground
// all of them, of which a pixel visits those above its horizons; on the ground per screen tile
// those that can shadow it, then those that cannot (no lookup; with the ground's table, no loop
// either: core/render/ground_lit.h), without those below its horizon (core/render/ground_tiles.h).
// Linear HDR out; alpha 1 marks geometry.
// The parts that have files of their own: the shadow lookups (shade_shadows.glsl), the ground's
// records and table (shade_ground.glsl), split-sum specular (shade_split_sum.glsl).
//
// Loop budget: llvmpipe stops a loop after 65535 iterations (Mesa 22.3 counts per loop; older
// versions may count per invocation), so the host picks the tap counts (frame.counts.blockerTaps,
// .filterTaps) such that lights * (1 + blocker + filter taps) stays below 60000 (tapsFor(),
// core/render/shadow_setup.h), and the light count is at most maxImageArrayLayers.
layout(set = 0, binding = 0, std140) uniform FrameBlock { RasterFrame frame; };
// The light records (RasterLight), the shadow records (RasterShadow) and, per draw, the maps to
// loop over (RasterMaterial.maps: blocks of [lookups, lit, PCSS lookups, indices...],
// gpu/raster/raster_ground.cpp uploadMapLists; the ground's draw has one block per tile, core/scene/
// ground_tiles.h), as uniform texel buffers of 32-bit unsigned texels, floats as their bits:
// field f of record r is texel r * RASTER_*_TEXELS + f (raster_layout.h).
// Not storage buffers: Mesa 22.3's llvmpipe loads one at an index it cannot prove uniform (a loop
// counter, or anything loaded) with a loop over the vector's 8 lanes that inserts each lane's
// value through the stack, a failed store-to-load forward per lane and component, which a
// profile shows as most of the shading pass; a texel fetch gathers. A uniform buffer would
// gather too, but holds at most 64 KiB, too little for 2048 lights' shadow records.
layout(set = 0, binding = 1) uniform usamplerBuffer lightTexels;
layout(set = 0, binding = 5) uniform usamplerBuffer shadowTexels;
layout(set = 0, binding = 8) uniform usamplerBuffer mapListTexels;
vec4 lightField(uint i, int f) { return uintBitsToFloat(texelFetch(lightTexels, int(i) * RASTER_LIGHT_TEXELS + f)); }
vec4 lightDirection(uint i) { return lightField(i, 0); }
vec4 lightRgb(uint i) { return lightField(i, 1); }
vec4 lightHiPoint(uint i, int k) { return lightField(i, 2 + k); }
uvec4 shadowField(uint i, int f) { return texelFetch(shadowTexels, int(i) * RASTER_SHADOW_TEXELS + f); }
vec4 shadowRow0(uint i) { return uintBitsToFloat(shadowField(i, 0)); }
vec4 shadowRow1(uint i) { return uintBitsToFloat(shadowField(i, 1)); }
vec4 shadowRow2(uint i) { return uintBitsToFloat(shadowField(i, 2)); }
vec4 shadowDirection(uint i) { return uintBitsToFloat(shadowField(i, 3)); }
vec4 shadowPenumbra(uint i) { return uintBitsToFloat(shadowField(i, 4)); }
vec4 shadowTexel(uint i) { return uintBitsToFloat(shadowField(i, 5)); }
uvec4 shadowRange(uint i) { return shadowField(i, 6); }
uint mapList(uint k) { return texelFetch(mapListTexels, int(k)).r; }
// RasterFrame.concentrated's entry e (RASTER_CONCENTRATED_*).
uint concentratedEntry(uint e) { return frame.concentrated[e / 4u][e % 4u]; }
layout(push_constant) uniform MaterialBlock { RasterMaterial material; };
// Pipeline variants (raster_pipelines.cpp, RasterShadeMode x kOneLightPerMap x kGroundDraw): PCSS soft
// shadows, or one bilinear 2x2 PCF tap per map, with or without PCSS for the concentrated
// part's maps. The hard variants have no other soft-shadow code: llvmpipe runs every lane of a
// branch anyway (masked), so the PCSS loops cost a hard-shadow pixel three texture fetches per
// light instead of one. Every shadow fetch uses the implicit-LOD texture(), cheaper on llvmpipe
// than textureGrad with explicit zero gradients (a LOD per pixel); the map has one level and
// the samplers' min = mag filter and maxLod = 0, so whatever
// the derivatives in the loop's non-uniform control flow, the LOD clamps to 0 and the result
// is the same.
layout(constant_id = 0) const bool kSoftShadows = true;
// Every map holds one light (no shadow groups: at most RasterOptions::shadowGroups lights, or
// incremental maps), light g being map g: the loop over a map's lights goes. llvmpipe runs a
// nested loop with a mask stack per outer iteration, which this variant does without.
layout(constant_id = 1) const bool kOneLightPerMap = false;
// The concentrated part's maps in a loop of their own (after the main one): PCSS (also in a hard
// pipeline) and their lights' L_hi ellipses. A variant of its own because llvmpipe runs a
// loop's body once, masked, even for a trip count of 0: with the loop in every hard pipeline, a
// hard render without such maps would pay one PCSS lookup (32 taps) per pixel.
layout(constant_id = 2) const bool kConcentratedLoop = false;
// The ground's draw (gpu/raster/raster_impl.h GroundState::draw): its tiles' lists and its table; the other draws
// instead loop over the maps above each pixel's horizons (main). A variant of its own for the
// same reason as above: each side's loops would cost the other a masked iteration.
layout(constant_id = 3) const bool kGroundDraw = false;

layout(location = 0) in vec3 worldPos;
layout(location = 1) in vec3 worldNormal;
layout(location = 0) out vec4 outColor;

const float PI = 3.14159265358979323846;
const float kMinAlpha = 1e-3;
const float kMinCos = 1e-4;
const float GOLDEN_ANGLE = 2.39996322972865332;
const vec3 Y = vec3(0.2126, 0.7152, 0.0722);

// A pixel's GGX lobe: brdf.h brdfCos()'s specular terms that do not depend on the light, once
// per pixel instead of once per light. on false (the renderer's furnace flag, or F90 = 0: a pure
// Lambert material): no lobe.
struct Lobe {
    vec3 f0;
    float f90, a2, nv;
    float rootV;  // sqrt(n.v^2 (1 - a2) + a2): the view's half of the height-correlated Smith term
    bool on;
};

// brdf.h brdfCos()'s GGX term times n.l (> 0), n.v >= 0 by the caller's flip.
vec3 ggxCos(Lobe m, vec3 n, vec3 v, vec3 l, float nl) {
    const vec3 hv = v + l;
    const float hh = dot(hv, hv);
    const vec3 h = hv * inversesqrt(max(hh, 1e-30));
    const float nh = max(dot(n, h), 0.0);
    const float vh = clamp(dot(v, h), 0.0, 1.0);
    const float w = 1.0 - vh, w2 = w * w;
    const float fw = w2 * w2 * w;  // (1 - v.h)^5
    const vec3 F = m.f0 + (vec3(m.f90) - m.f0) * fw;
    const float t = nh * nh * (m.a2 - 1.0) + 1.0;
    const float D = m.a2 / (PI * t * t);
    const float gv = nl * m.rootV;
    const float gl = m.nv * sqrt(nl * nl * (1.0 - m.a2) + m.a2);
    return m.on && hh > 0.0 ? F * (D * (0.5 / (gv + gl)) * nl) : vec3(0.0);
}

// The sums over shadow maps (main): color (n.l E), specHi and specLo shadowed, irrAll, hiAll and
// loAll the same unshadowed. specLo is what the light set alone renders for L_lo, loAll the same
// without shadows, so their luminance ratio is the lights' estimate of L_lo's visibility over
// the lobe.
struct Sums {
    vec3 color, specHi, specLo, irrAll, hiAll, loAll;
};

#include "shade_shadows.glsl"
#include "shade_ground.glsl"
#include "shade_split_sum.glsl"

// Light i's terms at this pixel, added to irr (n.l rgb: the diffuse term over diffuse / pi) and
// to hi and lo (its GGX term split by h = rgb.w, L_hi's share of the light: core/scene/
// split_sum.h); nothing below the visible side's geometric horizon (where the light would pass
// through the surface) or the shading normal's. discTaps > 0: L_hi's GGX term over its disc
// (discGgx; a trip count per draw, material.metallic.z, so that only narrow lobes pay).
void addLightTerms(uint i, Lobe lobe, vec3 ns, vec3 ng, vec3 v, int discTaps, inout vec3 irr, inout vec3 hi, inout vec3 lo) {
    const vec3 l = lightDirection(i).xyz;
    const float nl = dot(ns, l);
    if (dot(ng, l) <= 0.0 || nl <= 0.0) return;
    const vec4 rgbh = lightRgb(i);
    irr += nl * rgbh.rgb;
    const vec3 s = ggxCos(lobe, ns, v, l, nl) * rgbh.rgb;
    hi += (discTaps > 0 ? discGgx(i, lobe, ns, ng, v, discTaps) * rgbh.rgb : s) * rgbh.w;
    lo += s * (1.0 - rgbh.w);
}

// Shadow map g: the terms of its lights (one, or a group sharing the map), then one visibility
// for all of them, from map record rec (g, or for the concentrated loop its record in the sun
// array). lookup false: the map is known to leave this pixel unshadowed (a lit ground tile), so
// no lookup. soft: the concentrated loop's maps: PCSS even in a hard pipeline, from the finer
// sun array, and their lights' L_hi over its ellipse (discTaps, addLightTerms). pcss: in the
// soft pipeline, PCSS for this map; false: one tap, as in the hard pipeline (the lists' one-tap
// maps; a constant at every call, so that no pipeline runs both). cs rotates the pixel's tap
// disks for this map.
void addMap(uint g, uint rec, bool lookup, bool soft, bool pcss, Lobe lobe, vec3 ns, vec3 ng, vec3 v, bool shadows, vec2 cs,
            inout Sums s) {
    vec3 irr = vec3(0.0), hi = vec3(0.0), lo = vec3(0.0);
    const int discTaps = soft ? int(material.metallic.z) : 0;
    if (kOneLightPerMap) {
        addLightTerms(g, lobe, ns, ng, v, discTaps, irr, hi, lo);
    } else {
        const uint first = shadowRange(g).x, end = first + shadowRange(g).y;
        for (uint i = first; i < end; ++i) addLightTerms(i, lobe, ns, ng, v, discTaps, irr, hi, lo);
    }
    const float d = dot(irr, Y);
    s.irrAll += irr;
    s.hiAll += hi;
    s.loAll += lo;
    // No lookup where every light is below the horizon (irr = 0). The ground's hard lookups read
    // its records (groundVisibility, which gives 1 where the map's direction is below the
    // ground's horizon): a choice of the variant, not of a branch, whose both sides llvmpipe
    // would run.
    float vis = 1.0;
    const bool oneTap = !soft && !(kSoftShadows && pcss);
    if (kGroundDraw && oneTap) {
        if (lookup && shadows && d > 0.0) vis = groundVisibility(g);
    } else {
        // The map's own direction sets the normal offset and the receiver slope (for one light,
        // its direction, above the horizon here; for the concentrated loop its record's, a sun
        // map's looking along its lights' L_hi). A group whose mean direction is below this
        // receiver's horizon while some of its lights are above cannot see the receiver's side
        // in its map: those lights graze it (small n.l) and count as unshadowed.
        const float nlg = dot(ng, shadowDirection(soft ? rec : g).xyz);
        if (lookup && shadows && nlg > 0.0 && d > 0.0)
            vis = soft     ? visibility(true, rec, worldPos, ng, nlg, cs, int(frame.counts.blockerTaps), int(frame.counts.filterTaps))
                  : !oneTap ? visibility(false, g, worldPos, ng, nlg, cs, int(frame.counts.blockerTaps), int(frame.counts.filterTaps))
                            : hardVisibility(g, worldPos, ng, nlg);
    }
    s.color += irr * vis;
    s.specHi += hi * vis;
    s.specLo += lo * vis;
}

// The lowest set position of the 64 bits (lo, hi), cleared from them (some bit must be set).
uint takeLowestBit(inout uint lo, inout uint hi) {
    const uint k = lo != 0u ? uint(findLSB(lo)) : 32u + uint(findLSB(hi));
    if (lo != 0u) lo &= lo - 1u; else hi &= hi - 1u;
    return k;
}

void main() {
    const vec3 v = normalize(frame.eye.xyz - worldPos);
    // Two-sided (brdf.h): both normals flipped toward the viewer, so any winding renders.
    const vec3 g = cross(dFdx(worldPos), dFdy(worldPos));
    vec3 ns = normalize(worldNormal);
    // The geometric normal from the screen-space derivatives of the (planar) triangle; the
    // shading normal where those degenerate (a triangle seen exactly edge-on).
    vec3 ng = dot(g, g) > 0.0 ? normalize(g) : ns;
    if (dot(ng, v) < 0.0) ng = -ng;
    if (dot(ns, v) < 0.0) ns = -ns;

    const vec3 base = material.baseColorRoughness.rgb;
    const float metallic = clamp(material.metallic.x, 0.0, 1.0);
    const float rough = clamp(material.baseColorRoughness.a, 0.0, 1.0);
    const float specWeight = clamp(material.metallic.y, 0.0, 1.0);
    const vec3 diffuse = (1.0 - metallic) * base;
    const vec3 f0 = mix(vec3(0.04 * specWeight), base, metallic);
    const float f90 = mix(specWeight, 1.0, metallic);
    const float alpha = max(rough * rough, kMinAlpha);
    const uint flags = frame.counts.flags;
    const bool specular = (flags & RASTER_FLAG_NO_SPECULAR) == 0u && f90 > 0.0;
    const bool shadows = (flags & RASTER_FLAG_NO_SHADOW) == 0u;
    Lobe lobe;
    lobe.f0 = f0;
    lobe.f90 = f90;
    lobe.a2 = alpha * alpha;
    lobe.nv = max(dot(ns, v), kMinCos);
    lobe.rootV = sqrt(lobe.nv * lobe.nv * (1.0 - lobe.a2) + lobe.a2);
    lobe.on = specular;

    // Per-pixel rotation of the tap disks (interleaved gradient noise, deterministic).
    const float rot0 = 2.0 * PI * fract(52.9829189 * fract(dot(gl_FragCoord.xy, vec2(0.06711056, 0.00583715))));
    const vec2 cs0 = vec2(cos(rot0), sin(rot0));

    // The draw's maps: those to look up, then those known not to shadow it (two loops: on
    // llvmpipe a lookup skipped by a branch still runs, one skipped by a trip count does not).
    uint block = material.maps.x;
    if (kGroundDraw && material.maps.y != RASTER_MAPS_ONE_BLOCK)
        block += (uint(gl_FragCoord.y) / RASTER_GROUND_TILE) * material.maps.z + uint(gl_FragCoord.x) / RASTER_GROUND_TILE;
    const uint at = block * material.maps.w;
    // The ground with its table: no loop over its lit maps (below).
    const bool groundTable = kGroundDraw && material.maps.y == RASTER_MAPS_TILES_TABLE;
    const uint lookups = mapList(at), lit = kGroundDraw && !groundTable ? mapList(at + 1u) : 0u;
    // The first `pcss` lookups get PCSS, the rest one tap (the host's oneTap maps: those whose
    // lights carry a tiny share of the light, RasterOptions::pcssMinShare); in the hard
    // pipelines none. Two loops of each kind rather than a branch, whose both sides llvmpipe
    // would run.
    const uint pcss = kSoftShadows ? mapList(at + 2u) : 0u;
    const uint first = at + 3u;  // the block's maps
    Sums sums = Sums(vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0));
    // The tap disks turn by the golden angle from one looked-up map to the next, so that the
    // maps' sampling patterns do not line up. A rotation carried along the loop: computing each
    // map's own (from its index, or loaded per map) gives the same image but made llvmpipe's PCSS
    // code much slower, here and in the concentrated loop below (as a texel size passed in as a
    // parameter does, pcfTap); keep it carried.
    const vec2 golden = vec2(cos(GOLDEN_ANGLE), sin(GOLDEN_ANGLE));
    vec2 cs = cs0;
    // Off the ground (one list for the whole draw), first the list's positions whose light is above
    // both of this pixel's horizons, as bits, then a loop over those alone: the loop runs as many
    // times as the 4x2 pixels of one llvmpipe vector need, which on curved objects is about half
    // the list (a light below either horizon adds nothing, addLightTerms, and a branch around its
    // lookup would still run it). Positions past 64 go through the plain loops after it; so does the ground,
    // whose tiles already left out the lights below its horizon.
    const bool cull = kOneLightPerMap && !kGroundDraw;
    uint b0 = 0u, b1 = 0u;
    const uint nc = cull ? min(lookups, 64u) : 0u;
    for (uint k = 0u; k < nc; ++k) {
        const vec3 l = lightDirection(mapList(first + k)).xyz;
        const uint bit = dot(ng, l) > 0.0 && dot(ns, l) > 0.0 ? 1u : 0u;
        b0 |= k < 32u ? bit << k : 0u;
        b1 |= k >= 32u ? bit << (k - 32u) : 0u;
    }
    // The PCSS positions' bits apart (below pcss).
    const uvec2 pm = uvec2(pcss >= 32u ? ~0u : (1u << pcss) - 1u,
                           pcss >= 64u ? ~0u : pcss > 32u ? (1u << (pcss - 32u)) - 1u : 0u);
    uint p0 = b0 & pm.x, p1 = b1 & pm.y;
    b0 &= ~pm.x;
    b1 &= ~pm.y;
    while ((p0 | p1) != 0u) {
        const uint k = takeLowestBit(p0, p1);
        cs = rotated(cs, golden);
        addMap(mapList(first + k), mapList(first + k), true, false, true, lobe, ns, ng, v, shadows, cs, sums);
    }
    while ((b0 | b1) != 0u) {
        const uint k = takeLowestBit(b0, b1);
        addMap(mapList(first + k), mapList(first + k), true, false, false, lobe, ns, ng, v, shadows, cs, sums);
    }
    for (uint k = nc; k < pcss; ++k) {
        cs = rotated(cs, golden);
        addMap(mapList(first + k), mapList(first + k), true, false, true, lobe, ns, ng, v, shadows, cs, sums);
    }
    for (uint k = max(nc, pcss); k < lookups; ++k)
        addMap(mapList(first + k), mapList(first + k), true, false, false, lobe, ns, ng, v, shadows, cs, sums);
    for (uint k = 0u; k < lit; ++k)
        addMap(mapList(first + lookups + k), 0u, false, false, false, lobe, ns, ng, v, shadows, cs0, sums);
    // The lit maps' terms, from the ground's table (after the loops: it needs their sums).
    if (kGroundDraw && groundTable) addGroundTable(v, sums);
    // The maps of the concentrated part (frame.concentrated; the host leaves them out of the
    // lists above), with PCSS even in a hard pipeline, from the finer sun maps (record counts.shadowMaps
    // + s): the sun's penumbra is a pixel or two wide, and a hard tap renders it as a step, where
    // most of the remaining error against the reference lay. Their lights' L_hi goes over its
    // ellipse for narrow lobes (addMap's soft). Every pixel looks all of them up (a loop over
    // those maps only; a real loop on llvmpipe: no cost where there are none), so that map s
    // gets the same rotation whatever the ground tiles left out above: s + 1 golden steps from
    // half a step past the pixel's own.
    if (kConcentratedLoop) {
        const vec2 halfStep = vec2(cos(0.5 * GOLDEN_ANGLE), sin(0.5 * GOLDEN_ANGLE));
        vec2 r = rotated(cs0, halfStep);
        for (uint s = 0u; s < concentratedEntry(RASTER_CONCENTRATED_COUNT); ++s) {
            r = rotated(r, golden);
            addMap(concentratedEntry(RASTER_CONCENTRATED_FIRST + s), frame.counts.shadowMaps + s, true, true, true, lobe, ns, ng, v,
                   shadows, r, sums);
        }
    }
    vec3 color = sums.color, specHi = sums.specHi, specLo = sums.specLo;
    const float specLoAll = dot(sums.loAll, Y), diffAll = dot(sums.irrAll, Y);
    const float diffLit = dot(color, Y);
    color *= diffuse * (1.0 / PI);
    // Split-sum specular of L_lo (splitSumWeight) in place of the lights' L_lo, with the lights'
    // visibility (above); where no light with L_lo faces the lobe, that of their irradiance.
    const float t = specular ? splitSumWeight(alpha) : 0.0;
    vec3 spec = specHi + specLo;
    if (t > 0.0) {
        const float visLo = specLoAll > 1e-30 ? dot(specLo, Y) / specLoAll : diffAll > 1e-30 ? diffLit / diffAll : 1.0;
        spec = specHi + mix(specLo, splitSumLo(v, ns, rough, f0, f90) * visLo, t);
    }
    outColor = vec4(color + spec, 1.0);
}
