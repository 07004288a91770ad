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

// Columns per row chunk of the GPU scan: the inclusive row prefix inside a chunk is a
// subgroup shuffle-up scan over SAT_CHUNK lanes, so a device needs subgroups of >= 8 lanes.
#define SAT_CHUNK 8
#define SAT_CHUNK_LOG2 3
// Threads per workgroup of the SAT kernels (a multiple of every subgroup size >= 8 up to 64).
#define SAT_WG 64
// Rows that one invocation walks in the column pass. lavapipe stops any invocation after
// 65535 loop iterations in total, so this also bounds the work per invocation.
#define SAT_BAND_ROWS 128
// Copy-shader floor: elements (of 16 bytes) per invocation.
#define COPY_WG 64

#endif
