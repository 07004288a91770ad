#version 460
#extension GL_GOOGLE_include_directive : require
// Pass 1 (reads the map): per row, the weight sum of every chunk of SAT_CHUNK columns of each
// scanned channel, and per column, the weight sum over each band of SAT_BAND_ROWS rows of each
// built channel. Grid: x = column blocks of SAT_WG, y = bands.
#include "sat_common.glsl"

void main() {
    const uint u = laneColumn();
    const uint c = u / SAT_CHUNK;
    const uint b = gl_WorkGroupID.y;
    const bool last = chunkLane() == SAT_CHUNK - 1u && c < pc.chunks;
    const uint v0 = b * SAT_BAND_ROWS;
    const uint v1 = min(v0 + SAT_BAND_ROWS, pc.height);
    SatTables t = pc.tables;
    Floats rgb = t.rgb;
    Doubles rowTab = t.rowTab;
    const Column col = loadColumn(u);
    Doubles chunk[SAT_CHANNEL_COUNT];
    double acc[SAT_CHANNEL_COUNT];
    [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) chunk[ch] = t.chunk[ch], acc[ch] = 0.0lf;
    for (uint v = v0; v < v1; ++v) {
        double w[SAT_CHANNEL_COUNT];
        pixelWeights(rgb, loadRow(rowTab, v), col, u, v, w);
        [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
            if (hasChannel(ch)) acc[ch] += w[ch];
            if (!scanned(ch)) continue;
            const double s = chunkSum(w[ch]);
            if (last) chunk[ch].d[c * pc.height + v] = s;
        }
    }
    if (u >= pc.width) return;
    [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch)
        if (hasChannel(ch)) t.band[ch].d[b * pc.width + u] = acc[ch];
}
