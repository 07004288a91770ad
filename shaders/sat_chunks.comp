#version 460
#extension GL_GOOGLE_include_directive : require
// Pass 1 (reads the map): per row, the weight sum of every chunk of SAT_CHUNK columns of each
// scanned channel; per column, the weight sum over each band of SAT_BAND_ROWS rows of each
// built channel, and per chunk the sum of those. Grid: x = column blocks of SAT_WG, y = bands.
#include "sat_common.glsl"

void main() {
    const uint u = laneColumn();
    const uint c = u / SAT_CHUNK;
    const uint b = gl_WorkGroupID.y;
    const uint v0 = b * SAT_BAND_ROWS;
    const uint v1 = min(v0 + SAT_BAND_ROWS, pc.height);
    SatTables t = pc.tables;
    Floats rgb = t.rgb;
    Doubles rowTab = t.rowTab;
    const Column col = loadColumn(u);
    Doubles chunk[SAT_CHANNEL_COUNT];
    double acc[SAT_CHANNEL_COUNT];
    [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) chunk[ch] = t.chunk[ch], acc[ch] = 0.0lf;
    // Rows in blocks of SAT_CHUNK, as in pass 5: lane k of a chunk loads row (vb + k)'s factors
    // for the chunk and stores row (vb + k)'s chunk sums, one store per chunk and row.
    for (uint vb = v0; vb < v1; vb += SAT_CHUNK) {
        const uint vk = vb + chunkLane();
        const Row rowK = vk < v1 ? loadRow(rowTab, vk) : Row(0.0lf, 0.0lf, 0.0lf, 0.0lf, 0.0lf);
        double sumK[SAT_CHANNEL_COUNT];
        [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) sumK[ch] = 0.0lf;
        [[unroll]] for (uint k = 0; k < SAT_CHUNK; ++k) {
            const uint v = vb + k;
            if (v >= v1) break;
            double w[SAT_CHANNEL_COUNT];
            pixelWeights(rgb, broadcastRow(rowK, k), col, u, v, w);
            [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
                if (hasChannel(ch)) acc[ch] += w[ch];
                if (!scanned(ch)) continue;
                const double s = chunkSum(w[ch]);
                if (chunkLane() == k) sumK[ch] = s;
            }
        }
        if (vk < v1 && c < pc.chunks)
            [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch)
                if (scanned(ch)) chunk[ch].d[c * pc.height + vk] = sumK[ch];
    }
    // Every lane takes part in the chunk sums of the band column sums (lanes past the map hold 0).
    [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
        if (!hasChannel(ch)) continue;
        const double s = chunkSum(acc[ch]);
        if (chunkLane() == 0u && c < pc.chunks) t.bandChunk[ch].d[c * pc.bands + b] = s;
    }
    if (u >= pc.width) return;
    [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch)
        if (hasChannel(ch)) t.band[ch].d[b * pc.width + u] = acc[ch];
}
