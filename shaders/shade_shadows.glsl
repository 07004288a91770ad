// Included by shade.frag: the shadow maps' lookups, one bilinear PCF tap (hardVisibility) or
// PCSS (visibility), from the ordinary maps or the sun maps (gpu/raster/raster_shadows.cpp).

layout(set = 0, binding = 2) uniform sampler2DArray shadowDepth;         // raw depth, nearest
layout(set = 0, binding = 3) uniform sampler2DArrayShadow shadowCompare; // LESS_OR_EQUAL, bilinear
// The concentrated part's maps again, finer (gpu/raster/raster_impl.h SunShadowState): record
// counts.shadowMaps + s, layer range.z, for the concentrated loop.
layout(set = 0, binding = 9) uniform sampler2DArray sunDepth;
layout(set = 0, binding = 10) uniform sampler2DArrayShadow sunCompare;

// Shadow test with bilinear 2x2 PCF at texel offset o (receiver-plane depth: z follows the
// receiver's plane across the kernel, so wide kernels on slopes do not self-shadow). Implicit
// LOD although the calls sit in non-uniform control flow: the map has one level and the
// samplers' min = mag filter, so any LOD gives the same texels (see the header), and on
// llvmpipe texture() costs less than textureGrad / textureLod with a constant LOD, in the
// blocker search and in the filter alike.
// sun: from the sun maps (frame.sunShadow) instead of the ordinary ones (frame.shadow). The
// texel size is read from the frame block right here, not passed in as a parameter: with the
// same value passed in, llvmpipe's code for the PCSS loops ran much slower (as with the tap
// rotation below); keep it read here.
float pcfTap(bool sun, vec2 uv, float layer, float z, vec2 slope, float bias, vec2 o) {
    const vec4 c = vec4(uv + o * (sun ? frame.sunShadow.texelUv : frame.shadow.texelUv), layer, z + dot(slope, o) - bias);
    return sun ? texture(sunCompare, c) : texture(shadowCompare, c);
}

// Rotates the unit-disk tap t by the rotation (c, s).
vec2 rotated(vec2 t, vec2 cs) { return vec2(cs.x * t.x - cs.y * t.y, cs.y * t.x + cs.x * t.y); }

// Hard-shadow visibility of light i (one bilinear 2x2 PCF tap): no bounds test (outside the map the sampler's border depth 1 lights the receiver, and the depth
// range covers the whole scene), the same receiver-plane bias as the soft path.
float hardVisibility(uint i, vec3 p, vec3 ng, float nlg) {
    const vec4 row0 = shadowRow0(i), row1 = shadowRow1(i), row2 = shadowRow2(i);
    const vec4 texel = shadowTexel(i);
    const vec4 q = vec4(p + ng * (max(texel.x, texel.y) * sqrt(max(1.0 - nlg * nlg, 0.0))), 1.0);
    const vec3 c = vec3(dot(row0, q), dot(row1, q), dot(row2, q));
    const vec2 slope = vec2(dot(ng, row0.xyz) * texel.z, dot(ng, row1.xyz) * texel.w) / max(nlg, 0.05);
    const float bias = frame.shadow.slopeBias * (abs(slope.x) + abs(slope.y)) + shadowDirection(i).w;
    return texture(shadowCompare, vec4(c.xy * 0.5 + 0.5, float(i), c.z - bias));
}

// Visibility from map record i (an ordinary map, layer i, or with sun a sun map, layer range.z)
// of point p with geometric normal ng (facing the viewer and the light, nlg = ng . l > 0); cs
// rotates this pixel's tap disks.
float visibility(bool sun, uint i, vec3 p, vec3 ng, float nlg, vec2 cs, int nb, int np) {
    const float layer = sun ? float(shadowRange(i).z) : float(i);
    const vec4 row0 = shadowRow0(i), row1 = shadowRow1(i), row2 = shadowRow2(i);
    const vec4 texel = shadowTexel(i);
    // Normal offset: look up from a point one texel off the surface, scaled by sin(angle to the
    // light). For grazing lights the surface covers a sliver of the map and its own depth varies
    // by many units per texel, so no depth bias alone separates it from itself; stepping along
    // the normal moves the lookup beside that sliver.
    const vec4 q = vec4(p + ng * (max(texel.x, texel.y) * sqrt(max(1.0 - nlg * nlg, 0.0))), 1.0);
    const vec3 c = vec3(dot(row0, q), dot(row1, q), dot(row2, q));
    const vec2 uv = c.xy * 0.5 + 0.5;
    const float z = c.z;
    // Outside the map nothing casts (shadow_setup.h: the map covers every occluder's shadow).
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || z < 0.0 || z > 1.0) return 1.0;
    // Receiver plane: depth change per texel step along u and v; steep receivers clamped at
    // n.l = 0.05 (the normal offset covers those).
    const vec2 slope = vec2(dot(ng, row0.xyz) * texel.z, dot(ng, row1.xyz) * texel.w) / max(nlg, 0.05);
    // Slope-scaled bias: the 2x2 footprint's texel centres lie up to one texel from the tap in
    // each axis; plus a constant for the depth quantisation and the caster's own rasterisation.
    const float bias = frame.shadow.slopeBias * (abs(slope.x) + abs(slope.y)) + shadowDirection(i).w;

    const float penumbraPerDepth = shadowPenumbra(i).x;
    if (penumbraPerDepth <= 0.0 || np < 2)
        return pcfTap(sun, uv, layer, z, slope, bias, vec2(0.0));

    // PCSS. Blocker search over the widest penumbra any occluder between the map's nearest
    // occluder depth (penumbra.y: nothing drawn into the map lies nearer the light) and the
    // receiver could cast: (z - near) x range x tan(a) world units.
    const float maxR = sun ? frame.sunShadow.searchCap : frame.shadow.searchCap;
    const vec2 searchR = min(vec2(max(z - shadowPenumbra(i).y, 0.0) * penumbraPerDepth) / texel.xy, vec2(maxR));
    float blockerSum = 0.0;
    int blockers = 0;
    for (int k = 0; k < nb; ++k) {
        const vec2 o = rotated(frame.taps[k].search, cs) * searchR;
        const vec3 c = vec3(uv + o * (sun ? frame.sunShadow.texelUv : frame.shadow.texelUv), layer);
        const float d = sun ? texture(sunDepth, c).r : texture(shadowDepth, c).r;
        // The cleared depth (and the border's) is never a blocker: nothing lies beyond the far
        // plane to be shadowed by it, while the receiver plane extrapolated that far might
        // pass it (core/render/ground_tiles.h relies on this).
        if (d < 1.0 && d < z + dot(slope, o) - bias) {
            blockerSum += d;
            ++blockers;
        }
    }
    // A distant source of angular radius a: penumbra radius = (receiver - blocker) tan(a).
    // Nothing in range: the centre tap decides, as the filter loop's one iteration (a loop
    // trip count is the only per-pixel choice that saves work on llvmpipe).
    const bool found = blockers > 0;
    const float below = max(z - blockerSum / float(max(blockers, 1)), 0.0);
    // A sun map: its own kernel (RasterFrame.sunKernel: its lights' L_hi points, uv per unit of
    // depth below the blockers), not a disc; not rotated, since it is not round, and every
    // pixel gets the same points, so the penumbra has no noise.
    if (sun) {
        const int m = found ? RASTER_HI_POINTS : 1;
        const float scale = found ? below * frame.sunShadow.resolution : 0.0;  // texels per uv; none: the centre
        // By record (i = counts.shadowMaps + s for sun map s), not layer: where the ordinary maps stand in,
        // the record names their layer.
        const uint base = (i - frame.counts.shadowMaps) * uint(RASTER_HI_POINTS / 2);
        float sv = 0.0;
        for (int k = 0; k < m; ++k) {
            const vec4 kk = frame.sunKernel[base + uint(k) / 2u];
            const vec2 o = clamp(((k & 1) == 0 ? kk.xy : kk.zw) * scale, vec2(-maxR), vec2(maxR));
            sv += pcfTap(true, uv, layer, z, slope, bias, o);
        }
        return sv / float(m);
    }
    const float penumbra = below * penumbraPerDepth;
    const vec2 filterR = found ? clamp(vec2(penumbra) / texel.xy, vec2(0.5), vec2(maxR)) : vec2(0.0);
    const int n = found ? np : 1;
    float vis = 0.0;
    for (int k = 0; k < n; ++k) vis += pcfTap(sun, uv, layer, z, slope, bias, rotated(frame.taps[k].pcf, cs) * filterR);
    return vis / float(n);
}
