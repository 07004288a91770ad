// Embedded SPIR-V (compiled from shaders/ at build time) and compute pipelines.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gpu/vk/device.h"

namespace envlight::gpu {

// Throws VulkanError if no shader of that file name (e.g. "sat_chunks.comp") was embedded.
VkShaderModule createShaderModule(Context& ctx, const std::string& name);

struct ComputePipeline {
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    uint32_t pushBytes = 0;
};

struct ComputePipelineDesc {
    std::string shader;
    uint32_t pushBytes = 0;
    std::vector<uint32_t> specConstants;  // constant_id = index
    std::vector<VkDescriptorSetLayout> setLayouts;
    bool requireFullSubgroups = false;  // honoured where subgroup size control exists
};

ComputePipeline createComputePipeline(Context& ctx, const ComputePipelineDesc& desc);
void destroyComputePipeline(Context& ctx, ComputePipeline& p);

// Splits a dispatch whose group count exceeds maxComputeWorkGroupCount into several, passing
// the base group through the first push-constant word... callers that need more than the limit
// pass their own base; this returns the per-dimension limit.
uint32_t maxGroups(const Context& ctx, int dim);

// Timestamp queries, converted to nanoseconds with timestampPeriod.
class GpuTimer {
public:
    GpuTimer(Context& ctx, uint32_t count);
    ~GpuTimer();
    GpuTimer(const GpuTimer&) = delete;
    GpuTimer& operator=(const GpuTimer&) = delete;
    void reset(VkCommandBuffer cmd);
    void stamp(VkCommandBuffer cmd, uint32_t index, VkPipelineStageFlagBits stage = VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
    // Nanoseconds between two stamps (after the command buffer completed); 0 without timestamps.
    double elapsedNs(uint32_t from, uint32_t to);
    bool available() const { return pool_ != VK_NULL_HANDLE; }

private:
    Context& ctx_;
    VkQueryPool pool_ = VK_NULL_HANDLE;
    uint32_t count_ = 0;
};

}  // namespace envlight::gpu
