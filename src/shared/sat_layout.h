// Shared by C++ and GLSL: SAT channel numbering and compute workgroup sizes.
// GLSL includes this through GL_GOOGLE_include_directive; keep it to #define and plain ints.
#ifndef ENVLIGHT_SAT_LAYOUT_H
#define ENVLIGHT_SAT_LAYOUT_H

// Per-pixel weights, one SAT channel each. L = Y(rgb) * dOmega. Angles are centred
// (theta' = theta - pi/2, phi' = phi - pi) so that |theta'|, |phi'| <= pi/2, pi: it halves the
// magnitude of the moment sums and so the cancellation in sum(L phi'^2) - sum(L phi')^2 / sum(L).
#define SAT_L 0
#define SAT_LTHETA 1
#define SAT_LTHETA2 2
#define SAT_LPHI 3
#define SAT_LPHI2 4
#define SAT_R 5
#define SAT_G 6
#define SAT_B 7
#define SAT_LX 8
#define SAT_LY 9
#define SAT_LZ 10
#define SAT_CHANNEL_COUNT 11

// Row chunks of the GPU scan: SAT_CHUNK_LANES subgroup lanes (the in-chunk prefix is a
// shuffle scan over them, so a device needs subgroups of >= 8 lanes), each taking
// SAT_LANE_COLUMNS consecutive columns, so a chunk spans SAT_CHUNK columns. More columns per
// lane divide the chunk tables, the loads of the row factors and the scans over lanes by as much.
#define SAT_CHUNK_LANES 8
#define SAT_LANE_COLUMNS 4
#define SAT_CHUNK (SAT_CHUNK_LANES * SAT_LANE_COLUMNS)
// Threads per workgroup of the SAT kernels (a multiple of every subgroup size >= 8 up to 64).
#define SAT_WG 64
// Rows that one invocation walks in the column pass, in one loop. lavapipe stops a loop after
// 65535 iterations (per loop in Mesa 22.3: see core/render/shadow_setup.h), far
// above this; it also bounds the work per invocation.
#define SAT_BAND_ROWS 128
// Copy-shader floor: elements (of 16 bytes) per invocation.
#define COPY_WG 64

#endif

// ---- Buffer-address table and push constants of the SAT kernels (C++ and GLSL) ----
// The kernels reach every buffer through a device address (VK_KHR_buffer_device_address, core
// in 1.2): a channel plane of an 8192x4096 map in double is 256 MiB, twice lavapipe's
// maxStorageBufferRange, and with 11 channels, chunk and band tables there would be more
// descriptors than lavapipe's 32 per stage. Each plane is its own allocation, so every
// allocation stays below maxMemoryAllocationSize.
#ifndef ENVLIGHT_SAT_STRUCTS
#define ENVLIGHT_SAT_STRUCTS
#ifdef __cplusplus
#include <cstdint>
namespace envlight::gpu {
using uint = uint32_t;
#define SAT_ADDR(T) uint64_t
#else
#define SAT_ADDR(T) T
#endif

// rowTab: per row 5 doubles (solidAngle, theta', theta'^2, sin theta, cos theta);
// colTab: per column 4 doubles (phi', phi'^2, sin phi, cos phi); see core/lights/sat.h WeightTables.
#define SAT_ROW_STRIDE 5
#define SAT_COL_STRIDE 4

#ifndef __cplusplus
layout(buffer_reference, std430, buffer_reference_align = 8) buffer Doubles { double d[]; };
layout(buffer_reference, std430, buffer_reference_align = 8) readonly buffer Words { uint64_t w[]; };
layout(buffer_reference, std430, buffer_reference_align = 8) readonly buffer SatTables {
#else
struct SatTables {
#endif
    // Interleaved RGB float, read as 64-bit words (sat_common.glsl lanePixels): rows of
    // SatPush.rgbStride pixels (W rounded up to even, so that every lane's first float is at an
    // even index), then SAT_WG * SAT_LANE_COLUMNS pixels (a workgroup's columns) of zeros, so
    // that the lanes past the map's right edge read inside the buffer.
    SAT_ADDR(Words) rgb;
    SAT_ADDR(Doubles) rowTab;
    SAT_ADDR(Doubles) colTab;
    SAT_ADDR(Doubles) chunk[SAT_CHANNEL_COUNT];  // [ch][c * H + v]: row-chunk sums, then offsets
    SAT_ADDR(Doubles) band[SAT_CHANNEL_COUNT];   // [ch][b * W + u]: band column totals, then offsets
    SAT_ADDR(Doubles) bandChunk[SAT_CHANNEL_COUNT];  // [ch][c * bands + b]: chunk sums of those, then offsets
    SAT_ADDR(Doubles) sat[SAT_CHANNEL_COUNT];    // [ch][v * W + u]: the inclusive SAT
};

struct SatPush {
    SAT_ADDR(SatTables) tables;
    uint width;
    uint height;
    uint chunks;  // ceil(W / SAT_CHUNK)
    uint bands;   // ceil(H / SAT_BAND_ROWS)
    uint rgbStride;  // pixels per row of the rgb buffer: W rounded up to even
    uint pad;
};

#ifdef __cplusplus
static_assert(sizeof(SatTables) == 8 * (3 + 4 * SAT_CHANNEL_COUNT), "SatTables layout");
static_assert(sizeof(SatPush) == 32, "SatPush layout");
}  // namespace envlight::gpu
#endif
#undef SAT_ADDR
#endif
