#version 460
#extension GL_GOOGLE_include_directive : require
// Pass 5: S(u, v) = band offset + running sum of R(u, v') over the band's rows up to v, where
// the row prefix R is chunk offset + in-chunk scan for a scanned channel and derived from those
// for the others. Same grid as pass 1. Reads the map a second time but writes each table entry
// exactly once.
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
    // Rows in blocks of SAT_CHUNK: lane k of a chunk loads row (vb + k)'s factors and chunk
    // offsets, and the chunk's lanes share them by shuffles, so each is loaded once per chunk
    // instead of once per lane (every lane is a loop on lavapipe).
    for (uint vb = v0; vb < v1; vb += SAT_CHUNK) {
        const uint vk = vb + chunkLane();
        Row rowK = Row(0.0lf, 0.0lf, 0.0lf, 0.0lf, 0.0lf);
        double offK[SAT_CHANNEL_COUNT];
        [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) offK[ch] = 0.0lf;
        if (vk < v1) {
            rowK = loadRow(rowTab, vk);
            [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch)
                if (scanned(ch)) offK[ch] = chunk[ch].d[c * pc.height + vk];
        }
        [[unroll]] for (uint k = 0; k < SAT_CHUNK; ++k) {
            const uint v = vb + k;
            if (v >= v1) break;
            const Row row = broadcastRow(rowK, k);
            double w[SAT_CHANNEL_COUNT];
            pixelWeights(rgb, row, col, u, v, w);
            double p[SAT_CHANNEL_COUNT];
            [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch)
                p[ch] = scanned(ch) ? chunkBroadcast(offK[ch], k) + chunkScan(w[ch]) : 0.0lf;
            deriveRowPrefix(p, row);
            [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
                if (!hasChannel(ch)) continue;
                acc[ch] += p[ch];
                if (inside) sat[ch].d[v * pc.width + u] = acc[ch];
            }
        }
    }
}
