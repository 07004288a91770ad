#version 460
#extension GL_GOOGLE_include_directive : require
// Pass 3 (light): turns the band column sums of pass 1 into band totals of the row prefix,
//   T(b, u) = sum_{v in b} R(u, v) = sum_{v in b} off(c, v) + sum_{u' in chunk c, u' <= u} colsum(b, u'),
// in place. One invocation per chunk (x) and band (y), for every channel: the offsets of the
// derived channels come from those of the scanned ones row by row (deriveRowPrefix).
#include "sat_common.glsl"

void main() {
    const uint c = gl_GlobalInvocationID.x;
    const uint b = gl_WorkGroupID.y;
    if (c >= pc.chunks) return;
    SatTables t = pc.tables;
    Doubles rowTab = t.rowTab;
    Doubles chunk[SAT_CHANNEL_COUNT], band[SAT_CHANNEL_COUNT];
    double offsets[SAT_CHANNEL_COUNT];
    [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch)
        chunk[ch] = t.chunk[ch], band[ch] = t.band[ch], offsets[ch] = 0.0lf;
    const uint v0 = b * SAT_BAND_ROWS;
    const uint v1 = min(v0 + SAT_BAND_ROWS, pc.height);
    for (uint v = v0; v < v1; ++v) {
        double p[SAT_CHANNEL_COUNT];
        [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch)
            p[ch] = scanned(ch) ? chunk[ch].d[c * pc.height + v] : 0.0lf;
        deriveRowPrefix(p, loadRow(rowTab, v));
        [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch)
            if (hasChannel(ch)) offsets[ch] += p[ch];
    }
    const uint u0 = c * SAT_CHUNK;
    const uint u1 = min(u0 + SAT_CHUNK, pc.width);
    [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
        if (!hasChannel(ch)) continue;
        double prefix = 0.0lf;
        for (uint u = u0; u < u1; ++u) {
            prefix += band[ch].d[b * pc.width + u];
            band[ch].d[b * pc.width + u] = offsets[ch] + prefix;
        }
    }
}
