#version 460
#extension GL_GOOGLE_include_directive : require
// The floor for the SAT kernels: the same bytes with no scan. Reads each pixel's RGB once and
// writes one double per built channel per pixel, like pass 5 does, on the same grid (rows,
// then SAT_LANE_COLUMNS columns per lane), but with each lane's columns SAT_CHUNK_LANES apart
// instead of consecutive: measured 5-10 % faster on lavapipe (consecutive lanes write
// consecutive words), so the floor is the faster of the two orders.
#include "sat_common.glsl"

void main() {
    const uint v0 = gl_WorkGroupID.y * SAT_BAND_ROWS;
    const uint v1 = min(v0 + SAT_BAND_ROWS, pc.height);
    SatTables t = pc.tables;
    Floats rgb = t.rgb;
    Doubles sat[SAT_CHANNEL_COUNT];
    [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch) sat[ch] = t.sat[ch];
    for (uint v = v0; v < v1; ++v) {
        [[unroll]] for (uint m = 0; m < SAT_LANE_COLUMNS; ++m) {
            const uint u = laneColumnStrided(m);
            if (u >= pc.width) continue;
            const uint i = (v * pc.width + u) * 3u;
            const double x = double(rgb.f[i]) + double(rgb.f[i + 1]) + double(rgb.f[i + 2]);
            [[unroll]] for (uint ch = 0; ch < SAT_CHANNEL_COUNT; ++ch)
                if (hasChannel(ch)) sat[ch].d[v * pc.width + u] = x;
        }
    }
}
