#version 460
#extension GL_GOOGLE_include_directive : require
// Pass 4: exclusive prefix of the band totals down each column, in place. One invocation per
// column (x) and channel (y).
#include "sat_common.glsl"

void main() {
    const uint u = gl_GlobalInvocationID.x;
    const uint ch = gl_WorkGroupID.y;
    if (u >= pc.width || !hasChannel(ch)) return;
    Doubles band = pc.tables.band[ch];
    double acc = 0.0lf;
    for (uint b = 0; b < pc.bands; ++b) {
        const double s = band.d[b * pc.width + u];
        band.d[b * pc.width + u] = acc;
        acc += s;
    }
}
