// Shared by C++ and GLSL: the GPU cut evaluator's work items and results (shaders/cuts.comp).
#ifndef ENVLIGHT_CUT_LAYOUT_H
#define ENVLIGHT_CUT_LAYOUT_H

#define CUT_WG 64
// Candidates per invocation. Every work item has at most CUT_RUN candidates, so all
// invocations do about the same work (lavapipe hands out workgroup IDs in contiguous blocks:
// one item per whole region would give one thread the root and the others nothing).
#define CUT_RUN 16

#define CUT_METHOD_MEDIAN 0
#define CUT_METHOD_VARIANCE 1

#ifdef __cplusplus
#include <cstdint>
namespace envlight::gpu {
using uint = uint32_t;
#define CUT_ADDR(T) uint64_t
#else
#define CUT_ADDR(T) T
#endif

// One run of candidate positions [pos0, pos0 + count) on one axis of one region.
struct CutItem {
    int x0, y0, x1, y1;  // the region, half-open pixels
    int axis;            // 0: cut columns, 1: cut rows
    int pos0;
    int count;
    int pad;
};

// The best candidate of an item under (cost, distance to the middle, position).
struct CutResult {
    double cost;
    int position;
    int axis;
};

#ifndef __cplusplus
layout(buffer_reference, std430, buffer_reference_align = 8) buffer CutPlanes { Doubles p[5]; };
layout(buffer_reference, std430, buffer_reference_align = 16) readonly buffer CutItems { CutItem item[]; };
layout(buffer_reference, std430, buffer_reference_align = 8) writeonly buffer CutResults { CutResult r[]; };
#endif

struct CutPush {
    CUT_ADDR(CutPlanes) planes;  // L, L theta', L theta'^2, L phi', L phi'^2 (SAT channels 0-4)
    CUT_ADDR(CutItems) items;
    CUT_ADDR(CutResults) results;
    uint width;
    uint height;
    uint method;
    uint itemCount;
    uint itemBase;
    uint pad;
};

#ifdef __cplusplus
static_assert(sizeof(CutItem) == 32, "CutItem layout");
static_assert(sizeof(CutResult) == 16, "CutResult layout");
static_assert(sizeof(CutPush) == 48, "CutPush layout");
}  // namespace envlight::gpu
#endif
#undef CUT_ADDR
#endif
