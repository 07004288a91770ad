#include "gpu/lights/cuts_gpu.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "gpu/vk/vk_check.h"
#include "shared/cut_layout.h"

namespace envlight::gpu {

namespace {
constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT |
                                        VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
}

GpuCutEvaluator::GpuCutEvaluator(Context& ctx, const GpuSatTables& tables) : ctx_(ctx), tables_(tables) {
    if ((tables.channels & kCutChannels) != kCutChannels)
        throw std::invalid_argument("GPU cut evaluation needs the SAT's cut channels on the device");
    ComputePipelineDesc d;
    d.shader = "cuts.comp";
    d.pushBytes = sizeof(CutPush);
    pipeline_ = createComputePipeline(ctx, d);
    uint64_t addr[5];
    for (int c = 0; c < 5; ++c) addr[c] = tables.sat[c]->address;
    planes_ = OwnedBuffer(ctx, createBuffer(ctx, sizeof addr, kStorage, MemoryUse::Device));
    uploadToBuffer(ctx, planes_.get(), addr, sizeof addr);
}

GpuCutEvaluator::~GpuCutEvaluator() { destroyComputePipeline(ctx_, pipeline_); }

void GpuCutEvaluator::ensureCapacity(size_t items) {
    if (items <= capacity_) return;
    capacity_ = std::max(items, capacity_ * 2);
    items_ = OwnedBuffer(ctx_, createBuffer(ctx_, capacity_ * sizeof(CutItem), kStorage, MemoryUse::Upload));
    results_ = OwnedBuffer(ctx_, createBuffer(ctx_, capacity_ * sizeof(CutResult), kStorage, MemoryUse::Readback));
    // Both must be reachable by address; Upload/Readback memory is host-visible on every device
    // we know, and the address flag is honoured for any memory type.
}

void GpuCutEvaluator::bestCuts(Method method, const std::vector<Box>& regions, std::vector<CutChoice>& out) {
    out.assign(regions.size(), CutChoice{});
    const int W = tables_.width, H = tables_.height;
    // Work items: for each region, its preferred axis first (the median axis), then for the
    // variance method the other axis, in runs of CUT_RUN positions.
    std::vector<CutItem> items;
    std::vector<uint32_t> firstItem(regions.size() + 1, 0);
    std::vector<int> preferred(regions.size(), -1);
    for (size_t r = 0; r < regions.size(); ++r) {
        firstItem[r] = uint32_t(items.size());
        const Box& b = regions[r];
        preferred[r] = medianCutAxis(W, H, b);
        if (preferred[r] < 0) continue;
        for (int pass = 0; pass < (method == Method::Variance ? 2 : 1); ++pass) {
            const int axis = pass == 0 ? preferred[r] : 1 - preferred[r];
            const int lo = axis == 0 ? b.x0 : b.y0, hi = axis == 0 ? b.x1 : b.y1;
            for (int k = lo + 1; k < hi; k += CUT_RUN)
                items.push_back(CutItem{b.x0, b.y0, b.x1, b.y1, axis, k, std::min(CUT_RUN, hi - k), 0});
        }
    }
    firstItem[regions.size()] = uint32_t(items.size());
    if (items.empty()) return;
    ensureCapacity(items.size());
    uploadToBuffer(ctx_, items_.get(), items.data(), items.size() * sizeof(CutItem));

    CutPush push{planes_->address, items_->address, results_->address, uint32_t(W), uint32_t(H),
                 method == Method::MedianCut ? uint32_t(CUT_METHOD_MEDIAN) : uint32_t(CUT_METHOD_VARIANCE),
                 uint32_t(items.size()), 0, 0};
    GpuTimer timer(ctx_, 2);
    VkCommandBuffer cmd = beginOneShot(ctx_);
    timer.reset(cmd);
    timer.stamp(cmd, 0, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_.pipeline);
    // Split the dispatch where it would exceed maxComputeWorkGroupCount[0].
    const uint64_t perDispatch = uint64_t(maxGroups(ctx_, 0)) * CUT_WG;
    for (uint64_t base = 0; base < items.size(); base += perDispatch) {
        push.itemBase = uint32_t(base);
        vkCmdPushConstants(cmd, pipeline_.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(push), &push);
        const uint64_t n = std::min<uint64_t>(perDispatch, items.size() - base);
        vkCmdDispatch(cmd, uint32_t((n + CUT_WG - 1) / CUT_WG), 1, 1);
    }
    computeBarrier(cmd);
    timer.stamp(cmd, 1, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
    submitAndWait(ctx_, cmd);
    kernelMs_ += timer.elapsedNs(0, 1) * 1e-6;

    std::vector<CutResult> res(items.size());
    readbackFromBuffer(ctx_, results_.get(), res.data(), res.size() * sizeof(CutResult));
    // Host reduction with the full tie key of core/lights/cuts.h: (cost, axis rank, |2k-(lo+hi)|, k).
    for (size_t r = 0; r < regions.size(); ++r) {
        const Box& b = regions[r];
        bool found = false;
        double bestCost = 0;
        int bestRank = 0, bestK = 0, bestAxis = -1;
        int64_t bestDist = 0;
        for (uint32_t i = firstItem[r]; i < firstItem[r + 1]; ++i) {
            const CutResult& c = res[i];
            const int rank = c.axis == preferred[r] ? 0 : 1;
            const int lo = c.axis == 0 ? b.x0 : b.y0, hi = c.axis == 0 ? b.x1 : b.y1;
            const int64_t dist = std::llabs(2 * int64_t(c.position) - lo - hi);
            const bool better = !found || c.cost < bestCost ||
                                (c.cost == bestCost &&
                                 (rank < bestRank || (rank == bestRank && (dist < bestDist || (dist == bestDist && c.position < bestK)))));
            if (better) {
                found = true;
                bestCost = c.cost, bestRank = rank, bestK = c.position, bestAxis = c.axis, bestDist = dist;
            }
        }
        if (found) out[r] = CutChoice{bestAxis, bestK, bestCost};
    }
}

double cutCostErrorBound(const SummedAreaTable& sat, Method method, const Box& b, int axis, int position) {
    Box low, high;
    splitBox(b, axis, position, low, high);
    if (method == Method::MedianCut) return 2.0 * 2.0 * sat.boxSumErrorBound(SAT_L);
    return 2.0 * (boxVarianceErrorBound(sat, low) + boxVarianceErrorBound(sat, high));
}

}  // namespace envlight::gpu
