#version 460
#extension GL_GOOGLE_include_directive : require
// Pass 1 (reads the map): per row, the weight sum of every chunk of SAT_CHUNK columns of each
// scanned channel; per column, the weight sum over each band of SAT_BAND_ROWS rows of each
// built channel, and per chunk the sum of those. Grid: x = blocks of SAT_WG lanes, each
// SAT_LANE_COLUMNS columns (sat_common.glsl laneColumn), y = bands.
#include "sat_common.glsl"

void main() {
    const uint c = laneChunk();
    const uint b = gl_WorkGroupID.y;
    const uint v0 = b * SAT_BAND_ROWS;
    const uint v1 = min(v0 + SAT_BAND_ROWS, pc.height);
    SatTables t = pc.tables;
    Words rgb = t.rgb;
    Doubles rowTab = t.rowTab;
    uint u[SAT_LANE_COLUMNS];
    Column col[SAT_LANE_COLUMNS];
    double acc[SAT_LANE_COLUMNS][SAT_CHANNEL_COUNT];
    [[unroll]] for (uint m = 0; m < SAT_LANE_COLUMNS; ++m) {
        u[m] = laneColumn(m);
        col[m] = loadColumn(u[m]);
        [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) acc[m][ch] = 0.0lf;
    }
    Doubles chunk[SAT_CHANNEL_COUNT];
    [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) chunk[ch] = t.chunk[ch];
    // Rows in blocks of SAT_CHUNK_LANES, as in pass 4: lane k of a chunk loads row (vb + k)'s
    // factors for the chunk and stores row (vb + k)'s chunk sums, one store per chunk and row.
    for (uint vb = v0; vb < v1; vb += SAT_CHUNK_LANES) {
        const uint vk = vb + chunkLane();
        const Row rowK = loadRowBlock(rowTab, vb, v1);
        double sumK[SAT_CHANNEL_COUNT];
        [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) sumK[ch] = 0.0lf;
        [[unroll]] for (uint k = 0; k < SAT_CHUNK_LANES; ++k) {
            const uint v = vb + k;
            if (v >= v1) break;
            const Row row = broadcastRow(rowK, k);
            double lane[SAT_CHANNEL_COUNT];  // this lane's share of the chunk sum
            [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) lane[ch] = 0.0lf;
            vec3 px[SAT_LANE_COLUMNS];
            lanePixels(rgb, u[0], v, px);
            [[unroll]] for (uint m = 0; m < SAT_LANE_COLUMNS; ++m) {
                double w[SAT_CHANNEL_COUNT];
                pixelWeights(px[m], row, col[m], u[m], w);
                [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
                    if (hasChannel(ch)) acc[m][ch] += w[ch];
                    if (scanned(ch)) lane[ch] += w[ch];
                }
            }
            [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
                if (!scanned(ch)) continue;
                const double s = chunkSum(lane[ch]);
                if (chunkLane() == k) sumK[ch] = s;
            }
        }
        if (vk < v1 && c < pc.chunks)
            [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch)
                if (scanned(ch)) chunk[ch].d[c * pc.height + vk] = sumK[ch];
    }
    // Every lane takes part in the chunk sums of the band column sums (columns past the map hold 0).
    [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
        if (!hasChannel(ch)) continue;
        double a = 0.0lf;
        [[unroll]] for (uint m = 0; m < SAT_LANE_COLUMNS; ++m) a += acc[m][ch];
        const double s = chunkSum(a);
        if (chunkLane() == 0u && c < pc.chunks) t.bandChunk[ch].d[c * pc.bands + b] = s;
    }
    [[unroll]] for (uint m = 0; m < SAT_LANE_COLUMNS; ++m) {
        if (u[m] >= pc.width) continue;
        [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch)
            if (hasChannel(ch)) t.band[ch].d[b * pc.width + u[m]] = acc[m][ch];
    }
}
