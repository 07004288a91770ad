#version 460
#extension GL_GOOGLE_include_directive : require
// Pass 3 (light): turns the band column sums of pass 1 into band totals of the row prefix,
//   T(b, u) = sum_{v in b} R(u, v) = sum_{u' <= u} colsum(b, u')
//           = (sum of colsum(b, .) left of chunk c) + sum_{u' in chunk c, u' <= u} colsum(b, u'),
// in place; the first term is pass 2's prefix of the chunk sums of colsum. One invocation per
// chunk (x) and band (y), for every built channel.
#include "sat_common.glsl"

void main() {
    const uint c = gl_GlobalInvocationID.x;
    const uint b = gl_WorkGroupID.y;
    if (c >= pc.chunks) return;
    SatTables t = pc.tables;
    const uint u0 = c * SAT_CHUNK;
    const uint u1 = min(u0 + SAT_CHUNK, pc.width);
    [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
        if (!hasChannel(ch)) continue;
        Doubles band = t.band[ch];
        double prefix = t.bandChunk[ch].d[c * pc.bands + b];
        for (uint u = u0; u < u1; ++u) {
            prefix += band.d[b * pc.width + u];
            band.d[b * pc.width + u] = prefix;
        }
    }
}
