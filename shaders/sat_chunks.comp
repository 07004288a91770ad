#version 460
#extension GL_GOOGLE_include_directive : require
// Pass 1: the weight sum of every row chunk (SAT_CHUNK columns), per channel.
// Grid: x = column blocks of SAT_WG, y = bands of SAT_BAND_ROWS rows.
#include "sat_common.glsl"

void main() {
    const uint u = laneColumn();
    const uint c = u / SAT_CHUNK;
    const bool last = (gl_SubgroupInvocationID & (SAT_CHUNK - 1u)) == SAT_CHUNK - 1u;
    const uint v0 = gl_WorkGroupID.y * SAT_BAND_ROWS;
    const uint v1 = min(v0 + SAT_BAND_ROWS, pc.height);
    SatTables t = pc.tables;
    for (uint v = v0; v < v1; ++v) {
        double w[SAT_CHANNEL_COUNT];
        pixelWeights(u, v, w);
        [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) {
            if (!hasChannel(ch)) continue;
            const double s = chunkScan(w[ch]);
            if (last && c < pc.chunks) t.chunk[ch].d[c * pc.height + v] = s;
        }
    }
}
