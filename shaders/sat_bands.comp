#version 460
#extension GL_GOOGLE_include_directive : require
// Pass 3 (light): turns the band column sums of pass 1 into band totals of the row prefix,
//   T(b, u) = sum_{v in b} R(u, v) = sum_{v in b} off(c, v) + sum_{u' in chunk c, u' <= u} colsum(b, u'),
// in place. One invocation per chunk (x) and band (y), channel = z.
#include "sat_common.glsl"

void main() {
    const uint c = gl_GlobalInvocationID.x;
    const uint b = gl_WorkGroupID.y;
    const uint ch = gl_WorkGroupID.z;
    if (c >= pc.chunks || !hasChannel(ch)) return;
    Doubles chunk = pc.tables.chunk[ch];
    Doubles band = pc.tables.band[ch];
    const uint v0 = b * SAT_BAND_ROWS;
    const uint v1 = min(v0 + SAT_BAND_ROWS, pc.height);
    double offsets = 0.0lf;
    for (uint v = v0; v < v1; ++v) offsets += chunk.d[c * pc.height + v];
    const uint u0 = c * SAT_CHUNK;
    const uint u1 = min(u0 + SAT_CHUNK, pc.width);
    double prefix = 0.0lf;
    for (uint u = u0; u < u1; ++u) {
        prefix += band.d[b * pc.width + u];
        band.d[b * pc.width + u] = offsets + prefix;
    }
}
