// Included by shade.frag: split-sum specular (core/render/split_sum.h, gpu/raster/
// raster_inputs.cpp): the prefiltered map of L_lo and the BRDF table, and L_hi over its points for
// narrow lobes.

layout(set = 0, binding = 6) uniform sampler2D brdfLut;      // split_sum.h: (A, B) over (n.v, roughness)
layout(set = 0, binding = 7) uniform sampler2D prefiltered;  // split_sum.h: L_lo, mip k at roughness k / (levels - 1)

// L_hi of light i over its points (RasterLight.hiPoints: the centroids of `taps` cells of its
// pixels of equal energy, core/render/split_sum.h HiLobe): the mean of the GGX term over them,
// times n.l, per unit of irradiance. Why: a lobe about as narrow as the sun (chrome, roughness
// 0.15: alpha 0.0225 against the builtin sky's 0.02 rad sun) is not the lobe at the sun's
// centre: with the sun as one point the glint comes out too bright, and on bench_scene that one
// pixel is nearly all of the squared error at few lights. Widening alpha by the disc instead
// matches the peak only and gets the glint's shoulders wrong. Points below either horizon add
// nothing.
vec3 discGgx(uint i, Lobe lobe, vec3 ns, vec3 ng, vec3 v, int taps) {
    vec3 sum = vec3(0.0);
    for (int k = 0; k < taps; ++k) {
        const vec3 lk = lightHiPoint(i, k).xyz;
        const float nlk = dot(ns, lk);
        if (nlk > 0.0 && dot(ng, lk) > 0.0) sum += ggxCos(lobe, ns, v, lk, nlk);
    }
    return sum / float(max(taps, 1));
}

// The split-sum weight t of a lobe of width alpha: 1 for lobes much narrower than the lights'
// spacing (lightSpacing = sqrt(4 pi / N) rad, the side of a light's region), where N lights show N
// separate highlights instead of the map; 0 for lobes as wide as the spacing, where the lights
// resolve the lobe and their exact shadows are worth more; 0 without the prefiltered map.
float splitSumWeight(float alpha) {
    const RasterSplitSum s = frame.splitSum;
    return s.maxLod > 0.0 ? clamp(s.weightOffset - s.weightSlope * alpha / s.lightSpacing, 0.0, 1.0) : 0.0;
}

// L_lo's specular, unshadowed: the prefiltered map in the mirror direction times the BRDF table's
// scale and bias of (f0, f90).
vec3 splitSumLo(vec3 v, vec3 ns, float rough, vec3 f0, float f90) {
    const vec3 r = reflect(-v, ns);
    float phi = atan(r.x, -r.z);
    if (phi < 0.0) phi += 2.0 * PI;
    const vec2 uv = vec2(phi / (2.0 * PI), acos(clamp(r.y, -1.0, 1.0)) / PI);
    const vec3 env = textureLod(prefiltered, uv, rough * frame.splitSum.maxLod).rgb;
    const vec2 ab = textureLod(brdfLut, vec2(max(dot(ns, v), kMinCos), rough), 0.0).rg;
    return env * (f0 * ab.x + f90 * ab.y);
}
