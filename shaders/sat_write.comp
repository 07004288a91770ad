#version 460
#extension GL_GOOGLE_include_directive : require
// Pass 4: S(u, v) = band offset + running sum of R(u, v') over the band's rows up to v, where
// the row prefix R is chunk offset + in-chunk scan for a scanned channel and derived from those
// for the others. Same grid as pass 1. Reads the map a second time but writes each table entry
// exactly once.
#include "sat_common.glsl"

void main() {
    const uint c = min(laneChunk(), pc.chunks - 1u);
    const uint b = gl_WorkGroupID.y;
    const uint v0 = b * SAT_BAND_ROWS;
    const uint v1 = min(v0 + SAT_BAND_ROWS, pc.height);
    SatTables t = pc.tables;
    Words rgb = t.rgb;
    Doubles rowTab = t.rowTab;
    Doubles chunk[SAT_CHANNEL_COUNT], sat[SAT_CHANNEL_COUNT];
    [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) chunk[ch] = t.chunk[ch], sat[ch] = t.sat[ch];
    uint u[SAT_LANE_COLUMNS];
    bool inside[SAT_LANE_COLUMNS];
    Column col[SAT_LANE_COLUMNS];
    double acc[SAT_LANE_COLUMNS][SAT_CHANNEL_COUNT];
    [[unroll]] for (uint m = 0; m < SAT_LANE_COLUMNS; ++m) {
        u[m] = laneColumn(m);
        inside[m] = u[m] < pc.width;
        col[m] = loadColumn(u[m]);
        [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch)
            acc[m][ch] = (hasChannel(ch) && inside[m]) ? t.band[ch].d[b * pc.width + u[m]] : 0.0lf;
    }
    // Rows in blocks of SAT_CHUNK_LANES: lane k of a chunk loads row (vb + k)'s factors and
    // chunk offsets, and the chunk's lanes share them by shuffles, so each is loaded once per
    // chunk instead of once per lane (every lane is a loop on lavapipe).
    for (uint vb = v0; vb < v1; vb += SAT_CHUNK_LANES) {
        const uint vk = vb + chunkLane();
        const Row rowK = loadRowBlock(rowTab, vb, v1);
        double offK[SAT_CHANNEL_COUNT];
        [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) offK[ch] = 0.0lf;
        if (vk < v1)
            [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch)
                if (scanned(ch)) offK[ch] = chunk[ch].d[c * pc.height + vk];
        [[unroll]] for (uint k = 0; k < SAT_CHUNK_LANES; ++k) {
            const uint v = vb + k;
            if (v >= v1) break;
            const Row row = broadcastRow(rowK, k);
            // Row prefix left of this lane's columns: the chunk offset plus the exclusive scan of
            // the lanes' sums; then the prefix within the lane.
            double w[SAT_LANE_COLUMNS][SAT_CHANNEL_COUNT];
            double left[SAT_CHANNEL_COUNT];
            vec3 px[SAT_LANE_COLUMNS];
            lanePixels(rgb, u[0], v, px);
            [[unroll]] for (uint m = 0; m < SAT_LANE_COLUMNS; ++m) pixelWeights(px[m], row, col[m], u[m], w[m]);
            [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
                left[ch] = 0.0lf;
                if (!scanned(ch)) continue;
                double laneSum = 0.0lf;
                [[unroll]] for (uint m = 0; m < SAT_LANE_COLUMNS; ++m) laneSum += w[m][ch];
                left[ch] = chunkBroadcast(offK[ch], k) + chunkExclusiveScan(laneSum);
            }
            [[unroll]] for (uint m = 0; m < SAT_LANE_COLUMNS; ++m) {
                double p[SAT_CHANNEL_COUNT];
                [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
                    p[ch] = 0.0lf;
                    if (!scanned(ch)) continue;
                    left[ch] += w[m][ch];
                    p[ch] = left[ch];
                }
                deriveRowPrefix(p, row);
                [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
                    if (!hasChannel(ch)) continue;
                    acc[m][ch] += p[ch];
                    if (inside[m]) sat[ch].d[v * pc.width + u[m]] = acc[m][ch];
                }
            }
        }
    }
}
