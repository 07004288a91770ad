#version 460
#extension GL_GOOGLE_include_directive : require
#include "raster_layout.h"
// Shading pass: Lambert + GGX (core/brdf.h, term by term) summed over every light, each
// attenuated by its shadow map. Linear HDR out; alpha 1 marks geometry.
//
// Loop budget: lavapipe ends any invocation after 65535 loop iterations in total, so the host
// picks the tap counts (frame.counts.y, .z) such that lights * (1 + blocker + filter taps)
// stays below 60000 (raster.cpp, tapsFor()).
layout(set = 0, binding = 0, std140) uniform FrameBlock { RasterFrame frame; };
layout(set = 0, binding = 1, std430) readonly buffer LightBlock { RasterLight lights[]; };
layout(set = 0, binding = 2) uniform sampler2DArray shadowDepth;         // raw depth, nearest
layout(set = 0, binding = 3) uniform sampler2DArrayShadow shadowCompare; // LESS_OR_EQUAL, bilinear
layout(push_constant) uniform MaterialBlock { RasterMaterial material; };

layout(location = 0) in vec3 worldPos;
layout(location = 1) in vec3 worldNormal;
layout(location = 0) out vec4 outColor;

const float PI = 3.14159265358979323846;
const float GOLDEN_ANGLE = 2.39996322972865332;
const float kMinAlpha = 1e-3;
const float kMinCos = 1e-4;

// brdf.h brdfCos(): f(l, v) max(n.l, 0), n.v >= 0 by the caller's flip.
vec3 brdfCos(vec3 diffuse, vec3 f0, float alpha, vec3 n, vec3 v, vec3 l, float nl, bool specular) {
    vec3 f = diffuse * (1.0 / PI);
    if (specular) {
        const float nv = max(dot(n, v), kMinCos);
        vec3 h = v + l;
        const float hl = length(h);
        if (hl > 0.0) {
            h /= hl;
            const float nh = max(dot(n, h), 0.0);
            const float vh = clamp(dot(v, h), 0.0, 1.0);
            const float fw = pow(1.0 - vh, 5.0);
            const vec3 F = f0 + (vec3(1.0) - f0) * fw;
            const float a2 = alpha * alpha;
            const float t = nh * nh * (a2 - 1.0) + 1.0;
            const float D = a2 / (PI * t * t);
            const float gv = nl * sqrt(nv * nv * (1.0 - a2) + a2);
            const float gl = nv * sqrt(nl * nl * (1.0 - a2) + a2);
            f += F * (D * (0.5 / (gv + gl)));
        }
    }
    return f * nl;
}

// Point k of an n-point Vogel (sunflower) disk of radius 1, rotated by rot: evenly spread for
// any n, so the tap budget can be any number.
vec2 vogel(int k, int n, float rot) {
    const float r = sqrt((float(k) + 0.5) / float(n));
    const float a = float(k) * GOLDEN_ANGLE + rot;
    return r * vec2(cos(a), sin(a));
}

// Shadow test with bilinear 2x2 PCF at texel offset o (receiver-plane depth: z follows the
// receiver's plane across the kernel, so wide kernels on slopes do not self-shadow).
float pcfTap(vec2 uv, float layer, float z, vec2 slope, float bias, vec2 o) {
    const float texel = 1.0 / frame.shadow.x;
    return textureGrad(shadowCompare, vec4(uv + o * texel, layer, z + dot(slope, o) - bias), vec2(0.0), vec2(0.0));
}

// Visibility of light i from point p with geometric normal ng (facing the viewer and the light).
float visibility(uint i, vec3 p, vec3 ng, vec3 l, float nlg, float rot) {
    const mat4 M = lights[i].shadowClip;
    const vec4 c = M * vec4(p, 1.0);
    const vec2 uv = c.xy * 0.5 + 0.5;
    const float z = c.z;
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || z < 0.0 || z > 1.0) return 1.0;
    const float range = lights[i].rgb.w;
    const vec2 tw = lights[i].texel.xy;  // world size of a texel along u, v
    const float layer = float(i);
    // Receiver plane in light space: depth change per texel step along u and v (raster.cpp
    // derives it; the light's u, v axes are the normalised rows of M).
    const vec3 au = normalize(vec3(M[0][0], M[1][0], M[2][0]));
    const vec3 av = normalize(vec3(M[0][1], M[1][1], M[2][1]));
    const vec2 slope = vec2(dot(ng, au) * tw.x, dot(ng, av) * tw.y) / (max(nlg, 0.05) * range);
    // Slope-scaled bias: the 2x2 footprint's texel centres lie up to one texel from the tap in
    // each axis; plus a constant for the depth quantisation and the caster's own rasterisation.
    const float bias = frame.shadow.z * (abs(slope.x) + abs(slope.y)) + frame.shadow.w * max(tw.x, tw.y) / range;

    const float tanA = lights[i].direction.w;
    const int nb = int(frame.counts.y), np = int(frame.counts.z);
    if ((frame.counts.w & RASTER_FLAG_SOFT) == 0u || tanA <= 0.0 || np < 2)
        return pcfTap(uv, layer, z, slope, bias, vec2(0.0));

    // PCSS. Blocker search over the widest penumbra any occluder between the map's near plane
    // and the receiver could cast: (z * range) tan(alpha) world units.
    const float maxR = frame.shadow.y;
    const vec2 searchR = min(vec2(z * range * tanA) / tw, vec2(maxR));
    float blockerSum = 0.0;
    int blockers = 0;
    const float texel = 1.0 / frame.shadow.x;
    for (int k = 0; k < nb; ++k) {
        const vec2 o = vogel(k, nb, rot) * searchR;
        const float d = textureLod(shadowDepth, vec3(uv + o * texel, layer), 0.0).r;
        if (d < z + dot(slope, o) - bias) {
            blockerSum += d;
            ++blockers;
        }
    }
    if (blockers == 0) return pcfTap(uv, layer, z, slope, bias, vec2(0.0));  // nothing in range: the centre decides
    // A distant source of angular radius alpha: penumbra radius = (receiver - blocker) tan(alpha).
    const float penumbra = max(z - blockerSum / float(blockers), 0.0) * range * tanA;
    const vec2 filterR = clamp(vec2(penumbra) / tw, vec2(0.5), vec2(maxR));
    float vis = 0.0;
    for (int k = 0; k < np; ++k) vis += pcfTap(uv, layer, z, slope, bias, vogel(k, np, rot + 1.0) * filterR);
    return vis / float(np);
}

void main() {
    const vec3 v = normalize(frame.eye.xyz - worldPos);
    // Two-sided (brdf.h): both normals flipped toward the viewer, so any winding renders.
    vec3 ng = normalize(cross(dFdx(worldPos), dFdy(worldPos)));
    if (dot(ng, v) < 0.0) ng = -ng;
    vec3 ns = normalize(worldNormal);
    if (dot(ns, v) < 0.0) ns = -ns;

    const vec3 base = material.baseColorRoughness.rgb;
    const float metallic = clamp(material.metallic.x, 0.0, 1.0);
    const float rough = clamp(material.baseColorRoughness.a, 0.0, 1.0);
    const vec3 diffuse = (1.0 - metallic) * base;
    const vec3 f0 = mix(vec3(0.04), base, metallic);
    const float alpha = max(rough * rough, kMinAlpha);
    const uint flags = frame.counts.w;
    const bool specular = (flags & RASTER_FLAG_NO_SPECULAR) == 0u;
    const bool shadows = (flags & RASTER_FLAG_NO_SHADOW) == 0u;

    // Per-pixel rotation of the tap disks (interleaved gradient noise, deterministic), shifted
    // per light by the golden angle so that the lights' sampling patterns do not line up.
    const float ign = fract(52.9829189 * fract(dot(gl_FragCoord.xy, vec2(0.06711056, 0.00583715))));
    const float rot0 = 2.0 * PI * ign;

    vec3 color = vec3(0.0);
    const uint n = frame.counts.x;
    for (uint i = 0u; i < n; ++i) {
        const vec3 l = lights[i].direction.xyz;
        const float nlg = dot(ng, l);
        const float nl = dot(ns, l);
        // Below the visible side's geometric horizon the light would pass through the surface.
        if (nlg <= 0.0 || nl <= 0.0) continue;
        const vec3 f = brdfCos(diffuse, f0, alpha, ns, v, l, nl, specular);
        const float vis = shadows ? visibility(i, worldPos, ng, l, nlg, rot0 + float(i) * GOLDEN_ANGLE) : 1.0;
        color += f * lights[i].rgb.xyz * vis;
    }
    outColor = vec4(color, 1.0);
}
