#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
// Evaluates candidate cuts: one invocation per work item of at most CUT_RUN positions, each
// cost read in O(1) from the double SATs. Mirrors core/lights/cuts.cpp (medianCost, varianceCost,
// boxMoments, SummedAreaTable::boxSum) operation for operation, with `precise`, so on equal
// tables the costs are equal; the host reduces the items of a region with the same tie rules.
layout(buffer_reference, std430, buffer_reference_align = 8) readonly buffer Doubles { double d[]; };
#include "cut_layout.h"

layout(local_size_x = CUT_WG) in;
layout(push_constant) uniform PushBlock { CutPush pc; };

double at(Doubles p, int x, int y) { return p.d[uint(y) * pc.width + uint(x)]; }

// Half-open box [b.x, b.z) x [b.y, b.w), not empty.
double boxSum(Doubles p, ivec4 b) {
    const int x0 = b.x - 1, y0 = b.y - 1, x1 = b.z - 1, y1 = b.w - 1;
    precise double s = at(p, x1, y1);
    if (x0 >= 0) s -= at(p, x0, y1);
    if (y0 >= 0) s -= at(p, x1, y0);
    if (x0 >= 0 && y0 >= 0) s += at(p, x0, y0);
    return s;
}

// sum L((phi - phi_c)^2 + (theta - theta_c)^2) = (T2 - T1^2/E) + (P2 - P1^2/E), each clamped at 0;
// 0 for a box without energy (no NaN).
double variance(CutPlanes planes, ivec4 b) {
    const double E = boxSum(planes.p[0], b);
    if (!(E > 0.0lf)) return 0.0lf;
    const double t1 = boxSum(planes.p[1], b), t2 = boxSum(planes.p[2], b);
    const double p1 = boxSum(planes.p[3], b), p2 = boxSum(planes.p[4], b);
    precise double vt = t2 - t1 * t1 / E;
    precise double vp = p2 - p1 * p1 / E;
    precise double v = max(0.0lf, vt) + max(0.0lf, vp);
    return v;
}

void main() {
    const uint i = pc.itemBase + gl_GlobalInvocationID.x;
    if (i >= pc.itemCount) return;
    const CutItem it = pc.items.item[i];
    CutPlanes planes = pc.planes;
    const ivec4 box = ivec4(it.x0, it.y0, it.x1, it.y1);
    const int lo = it.axis == 0 ? it.x0 : it.y0, hi = it.axis == 0 ? it.x1 : it.y1;
    double bestCost = 0.0lf;
    int bestK = -1;
    int64_t bestDist = 0;
    for (int j = 0; j < it.count && j < CUT_RUN; ++j) {
        const int k = it.pos0 + j;
        ivec4 low = box, high = box;
        if (it.axis == 0) {
            low.z = k;
            high.x = k;
        } else {
            low.w = k;
            high.y = k;
        }
        double cost;
        if (pc.method == CUT_METHOD_MEDIAN) {
            precise double d = boxSum(planes.p[0], low) - boxSum(planes.p[0], high);
            cost = abs(d);
        } else {
            cost = max(variance(planes, low), variance(planes, high));
        }
        const int64_t dist = abs(2 * int64_t(k) - int64_t(lo) - int64_t(hi));
        if (bestK < 0 || cost < bestCost || (cost == bestCost && (dist < bestDist || (dist == bestDist && k < bestK)))) {
            bestCost = cost;
            bestK = k;
            bestDist = dist;
        }
    }
    pc.results.r[i] = CutResult(bestCost, bestK, it.axis);
}
