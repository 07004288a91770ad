#version 460
#extension GL_GOOGLE_include_directive : require
// Pass 2: exclusive prefix of the chunk sums along each row, in place: chunk c of row v then
// holds the sum of the row's columns left of the chunk. One invocation per row (x) and
// scanned channel (y); the [c * H + v] layout makes neighbouring invocations read neighbouring
// words.
#include "sat_common.glsl"

void main() {
    const uint v = gl_GlobalInvocationID.x;
    const uint ch = gl_WorkGroupID.y;
    if (v >= pc.height || !scanned(ch)) return;
    Doubles chunk = pc.tables.chunk[ch];
    double acc = 0.0lf;
    for (uint c = 0; c < pc.chunks; ++c) {
        const double s = chunk.d[c * pc.height + v];
        chunk.d[c * pc.height + v] = acc;
        acc += s;
    }
}
