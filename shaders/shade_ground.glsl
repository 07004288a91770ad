// Included by shade.frag: the ground's shortcuts (gpu/raster/raster_ground.cpp): its hard
// lookups folded into records of their own, and its table of the lit maps' terms.

// The ground's table (core/render/ground_lit.h): layer 0 L_hi's GGX terms, layer 1 L_lo's, over
// the lights of its lit and looked-up maps, by view direction (groundLitUv).
layout(set = 0, binding = 11) uniform sampler2DArray groundLit;

// Hard-shadow visibility of ordinary map g on the ground (its pipeline variant): record base + g
// (frame.ground.firstRecord) holds hardVisibility's lookup for the ground's own normal, the normal
// offset, receiver slope and bias folded into one affine map of the position (gpu/raster/raster_ground.cpp
// prepareGroundRecords): two vec4 loads and the set-up less per lookup than hardVisibility.
float groundVisibility(uint g) {
    const uint r = uint(frame.ground.firstRecord) + g;
    const vec4 q = vec4(worldPos, 1.0);
    return texture(shadowCompare, vec4(dot(shadowRow0(r), q), dot(shadowRow1(r), q), float(g),
                                       dot(shadowRow2(r), q)));
}

// Where the view direction v falls in the ground's table: core/render/ground_lit.cpp
// groundLitUv, hemi-octahedral, the square's radius r stored at 1 - sqrt(1 - r).
vec2 groundLitUv(vec3 v) {
    const float x = dot(v, frame.ground.tangent), y = dot(v, frame.ground.bitangent), z = max(dot(v, frame.ground.normal), 0.0);
    const vec2 p = vec2(x, y) / max(abs(x) + abs(y) + z, 1e-30);
    const float r = abs(p.x) + abs(p.y);
    const vec2 w = p * ((1.0 - sqrt(max(1.0 - r, 0.0))) / max(r, 1e-30));
    return vec2(w.x + w.y, w.x - w.y) * 0.5 + 0.5;
}

// The lit maps' terms as the table's sum over the lit and looked-up maps less the looked-up
// maps' unshadowed terms (all that the sums hold so far); clamped at 0 against the
// cancellation's rounding.
void addGroundTable(vec3 v, inout Sums sums) {
    const vec2 uv = groundLitUv(v);
    const vec3 irr = max(frame.ground.irradiance - sums.irrAll, vec3(0.0));
    const vec3 hi = max(textureLod(groundLit, vec3(uv, 0.0), 0.0).rgb - sums.hiAll, vec3(0.0));
    const vec3 lo = max(textureLod(groundLit, vec3(uv, 1.0), 0.0).rgb - sums.loAll, vec3(0.0));
    sums.color += irr;
    sums.specHi += hi;
    sums.specLo += lo;
    sums.irrAll += irr;
    sums.hiAll += hi;
    sums.loAll += lo;
}
