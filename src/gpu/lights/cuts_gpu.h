// GPU cut evaluation: every candidate position of a batch of regions is costed in parallel by
// shaders/cuts.comp from the device-resident double SATs, each invocation reducing a run of
// CUT_RUN positions; the host reduces the runs of each region with the tie rules of
// core/lights/cuts.h. Plugs into partitionMap() as a CutEvaluator.
//
// Agreement with the CPU double path: the kernel mirrors the CPU's cost arithmetic, so the
// only difference is the tables' rounding. Where the two choose different cuts, both cuts'
// costs agree within cutCostErrorBound() (the tie was within the tables' precision).
#pragma once

#include "core/lights/cuts.h"
#include "gpu/lights/sat_gpu.h"

namespace envlight::gpu {

class GpuCutEvaluator : public CutEvaluator {
public:
    // `tables` must hold kCutChannels and outlive the evaluator.
    GpuCutEvaluator(Context& ctx, const GpuSatTables& tables);
    ~GpuCutEvaluator() override;
    GpuCutEvaluator(const GpuCutEvaluator&) = delete;
    GpuCutEvaluator& operator=(const GpuCutEvaluator&) = delete;

    void bestCuts(Method method, const std::vector<Box>& regions, std::vector<CutChoice>& out) override;

    double kernelMs() const { return kernelMs_; }  // timestamps, summed over calls

private:
    void ensureCapacity(size_t items);

    Context& ctx_;
    const GpuSatTables& tables_;
    ComputePipeline pipeline_;
    OwnedBuffer planes_, items_, results_;
    size_t capacity_ = 0;
    double kernelMs_ = 0;
};

// How far apart two candidates' true costs can be while rounding makes them look tied or
// swapped: twice (CPU and GPU tables) the sum of both halves' cost error bounds.
double cutCostErrorBound(const SummedAreaTable& sat, Method method, const Box& b, int axis, int position);

}  // namespace envlight::gpu
