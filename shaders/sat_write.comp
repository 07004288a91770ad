#version 460
#extension GL_GOOGLE_include_directive : require
// Pass 5: S(u, v) = band offset + running sum of R(u, v') over the band's rows up to v.
// Same grid as pass 1. Reads the input a third time (12 bytes a pixel) but writes each table
// entry exactly once.
#include "sat_common.glsl"

void main() {
    const uint u = laneColumn();
    const uint c = min(u / SAT_CHUNK, pc.chunks - 1u);
    const uint b = gl_WorkGroupID.y;
    const uint v0 = b * SAT_BAND_ROWS;
    const uint v1 = min(v0 + SAT_BAND_ROWS, pc.height);
    const bool inside = u < pc.width;
    SatTables t = pc.tables;
    Floats rgb = t.rgb;
    Doubles rowTab = t.rowTab;
    const Column col = loadColumn(u);
    Doubles chunk[SAT_CHANNEL_COUNT], sat[SAT_CHANNEL_COUNT];
    double acc[SAT_CHANNEL_COUNT];
    [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
        chunk[ch] = t.chunk[ch];
        sat[ch] = t.sat[ch];
        acc[ch] = (hasChannel(ch) && inside) ? t.band[ch].d[b * pc.width + u] : 0.0lf;
    }
    for (uint v = v0; v < v1; ++v) {
        double w[SAT_CHANNEL_COUNT];
        pixelWeights(rgb, rowTab, col, u, v, w);
        [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
            if (!hasChannel(ch)) continue;
            const double s = chunkScan(w[ch]);
            acc[ch] += chunk[ch].d[c * pc.height + v] + s;
            if (inside) sat[ch].d[v * pc.width + u] = acc[ch];
        }
    }
}
