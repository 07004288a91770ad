#version 460
#extension GL_GOOGLE_include_directive : require
// Pass 2: exclusive prefix of the chunk sums along each row, in place: chunk c of row v then
// holds the sum of the row's columns left of the chunk. The same for the chunk sums of the
// band column sums along each band. One invocation per (scanned channel, row), then per (built
// channel, band), in one x range: lavapipe splits a dispatch's workgroups between its threads
// in contiguous ranges, so a grid with empty parts (unscanned channels) runs on fewer threads.
// The [c * rows + v] layout makes neighbouring invocations read neighbouring words.
#include "sat_common.glsl"

// The k-th channel (from 0) whose bit is set in mask.
uint nthChannel(uint mask, uint k) {
    for (uint c = 0u; c < SAT_CHANNEL_COUNT; ++c) {
        if (((mask >> c) & 1u) == 0u) continue;
        if (k == 0u) return c;
        --k;
    }
    return SAT_CHANNEL_COUNT;
}

void main() {
    const uint x = gl_GlobalInvocationID.x;
    const uint rowItems = uint(bitCount(SCAN_MASK)) * pc.height;
    const bool band = x >= rowItems;
    const uint rows = band ? pc.bands : pc.height;
    const uint i = band ? x - rowItems : x;
    const uint ch = nthChannel(band ? CHANNEL_MASK : SCAN_MASK, i / rows);
    if (ch >= SAT_CHANNEL_COUNT) return;
    const uint v = i % rows;
    Doubles chunk = band ? pc.tables.bandChunk[ch] : pc.tables.chunk[ch];
    double acc = 0.0lf;
    for (uint c = 0; c < pc.chunks; ++c) {
        const double s = chunk.d[c * rows + v];
        chunk.d[c * rows + v] = acc;
        acc += s;
    }
}
