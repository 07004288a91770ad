#version 460
#extension GL_GOOGLE_include_directive : require
// Pass 3: per column, the sum over each band's rows of the row prefix R(u, v)
// (= chunk offset + in-chunk scan). Same grid as pass 1.
#include "sat_common.glsl"

void main() {
    const uint u = laneColumn();
    const uint c = min(u / SAT_CHUNK, pc.chunks - 1u);
    const uint b = gl_WorkGroupID.y;
    const uint v0 = b * SAT_BAND_ROWS;
    const uint v1 = min(v0 + SAT_BAND_ROWS, pc.height);
    SatTables t = pc.tables;
    double acc[SAT_CHANNEL_COUNT];
    [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) acc[ch] = 0.0lf;
    for (uint v = v0; v < v1; ++v) {
        double w[SAT_CHANNEL_COUNT];
        pixelWeights(u, v, w);
        [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
            if (!hasChannel(ch)) continue;
            const double s = chunkScan(w[ch]);
            acc[ch] += t.chunk[ch].d[c * pc.height + v] + s;
        }
    }
    if (u >= pc.width) return;
    [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch)
        if (hasChannel(ch)) t.band[ch].d[b * pc.width + u] = acc[ch];
}
