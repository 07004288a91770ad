// Shared by the SAT kernels. Mirrors core/lights/sat.cpp pixelWeights() operation for operation
// (`precise` forbids fused multiply-adds), so GPU and CPU weights are bit-identical and the
// builds differ only in summation order.
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle_relative : require
#extension GL_EXT_control_flow_attributes : require

#include "sat_layout.h"

layout(local_size_x = SAT_WG) in;
layout(push_constant) uniform PushBlock { SatPush pc; };
// Bit c set: channel c is built. A specialization constant, so absent channels compile away.
layout(constant_id = 0) const uint CHANNEL_MASK = 0x7FFu;

bool hasChannel(uint c) { return ((CHANNEL_MASK >> c) & 1u) != 0u; }

// Column of this lane: consecutive subgroup lanes take consecutive columns, so every aligned
// group of SAT_CHUNK lanes is one row chunk (needs a subgroup size that is a multiple of 8).
uint laneColumn() { return gl_WorkGroupID.x * SAT_WG + gl_SubgroupID * gl_SubgroupSize + gl_SubgroupInvocationID; }

// Per-lane column factors, loaded once per invocation (they do not change down a column).
struct Column {
    double phi, phi2, sinPhi, cosPhi;
};

Column loadColumn(uint u) {
    Column c = Column(0.0lf, 0.0lf, 0.0lf, 0.0lf);
    if (u < pc.width) {
        Doubles col = pc.tables.colTab;
        c = Column(col.d[u * SAT_COL_STRIDE + 0], col.d[u * SAT_COL_STRIDE + 1], col.d[u * SAT_COL_STRIDE + 2],
                   col.d[u * SAT_COL_STRIDE + 3]);
    }
    return c;
}

// The buffer references are passed in, not re-read from the address table: a store through
// one reference may alias the table as far as the compiler knows, so it would reload them.
void pixelWeights(Floats rgb, Doubles rowTab, Column col, uint u, uint v, out double w[SAT_CHANNEL_COUNT]) {
    [[unroll]] for (uint c = 0; c < SAT_CHANNEL_COUNT; ++c) w[c] = 0.0lf;
    if (u >= pc.width) return;
    const uint i = (v * pc.width + u) * 3u;
    precise double dw = rowTab.d[v * SAT_ROW_STRIDE + 0];
    precise double r = double(rgb.f[i + 0]) * dw;
    precise double g = double(rgb.f[i + 1]) * dw;
    precise double b = double(rgb.f[i + 2]) * dw;
    precise double L = 0.2126lf * r + 0.7152lf * g + 0.0722lf * b;
    precise double st = rowTab.d[v * SAT_ROW_STRIDE + 3];
    w[SAT_L] = L;
    if (hasChannel(SAT_LTHETA)) w[SAT_LTHETA] = L * rowTab.d[v * SAT_ROW_STRIDE + 1];
    if (hasChannel(SAT_LTHETA2)) w[SAT_LTHETA2] = L * rowTab.d[v * SAT_ROW_STRIDE + 2];
    w[SAT_LPHI] = L * col.phi;
    w[SAT_LPHI2] = L * col.phi2;
    w[SAT_R] = r;
    w[SAT_G] = g;
    w[SAT_B] = b;
    precise double sx = col.sinPhi * st;
    precise double sz = col.cosPhi * st;
    w[SAT_LX] = L * sx;
    if (hasChannel(SAT_LY)) w[SAT_LY] = L * rowTab.d[v * SAT_ROW_STRIDE + 4];
    w[SAT_LZ] = L * -sz;
}

// Inclusive prefix over each aligned group of SAT_CHUNK lanes (Hillis-Steele, 3 shuffles).
// No barrier: the whole scan stays inside one subgroup.
double chunkScan(double x) {
    const uint lane = gl_SubgroupInvocationID & (SAT_CHUNK - 1u);
    [[unroll]] for (uint off = 1u; off < SAT_CHUNK; off <<= 1u) {
        double y = subgroupShuffleUp(x, off);
        if (lane >= off) x += y;
    }
    return x;
}
