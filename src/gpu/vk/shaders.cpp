#include "gpu/vk/shaders.h"

#include <cstring>

#include "gpu/vk/embedded_shaders.h"
#include "gpu/vk/vk_check.h"

namespace envlight::gpu {

VkShaderModule createShaderModule(Context& ctx, const std::string& name) {
    for (size_t i = 0; i < kEmbeddedShaderCount; ++i) {
        if (name != kEmbeddedShaders[i].name) continue;
        VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
        ci.codeSize = kEmbeddedShaders[i].bytes;
        ci.pCode = kEmbeddedShaders[i].code;
        VkShaderModule m;
        VK_CHECK(vkCreateShaderModule(ctx.device, &ci, nullptr, &m));
        return m;
    }
    throw VulkanError("shader " + name + " was not embedded at build time");
}

ComputePipeline createComputePipeline(Context& ctx, const ComputePipelineDesc& desc) {
    ComputePipeline p;
    p.pushBytes = desc.pushBytes;
    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, desc.pushBytes};
    VkPipelineLayoutCreateInfo li{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    li.setLayoutCount = uint32_t(desc.setLayouts.size());
    li.pSetLayouts = desc.setLayouts.data();
    li.pushConstantRangeCount = desc.pushBytes ? 1 : 0;
    li.pPushConstantRanges = &range;
    VK_CHECK(vkCreatePipelineLayout(ctx.device, &li, nullptr, &p.layout));

    std::vector<VkSpecializationMapEntry> entries(desc.specConstants.size());
    for (size_t i = 0; i < entries.size(); ++i) entries[i] = {uint32_t(i), uint32_t(i * 4), 4};
    VkSpecializationInfo spec{uint32_t(entries.size()), entries.data(), desc.specConstants.size() * 4,
                              desc.specConstants.data()};
    VkShaderModule module = createShaderModule(ctx, desc.shader);
    VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    ci.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = module;
    ci.stage.pName = "main";
    ci.stage.pSpecializationInfo = entries.empty() ? nullptr : &spec;
    if (desc.requireFullSubgroups && ctx.subgroupSizeControl)
        ci.stage.flags |= VK_PIPELINE_SHADER_STAGE_CREATE_REQUIRE_FULL_SUBGROUPS_BIT_EXT;
    ci.layout = p.layout;
    const VkResult r = vkCreateComputePipelines(ctx.device, VK_NULL_HANDLE, 1, &ci, nullptr, &p.pipeline);
    vkDestroyShaderModule(ctx.device, module, nullptr);
    VK_CHECK(r);
    return p;
}

void destroyComputePipeline(Context& ctx, ComputePipeline& p) {
    if (p.pipeline) vkDestroyPipeline(ctx.device, p.pipeline, nullptr);
    if (p.layout) vkDestroyPipelineLayout(ctx.device, p.layout, nullptr);
    p = ComputePipeline{};
}

uint32_t maxGroups(const Context& ctx, int dim) { return ctx.props.limits.maxComputeWorkGroupCount[dim]; }

GpuTimer::GpuTimer(Context& ctx, uint32_t count) : ctx_(ctx), count_(count) {
    if (!ctx.timestamps) return;
    VkQueryPoolCreateInfo ci{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    ci.queryType = VK_QUERY_TYPE_TIMESTAMP;
    ci.queryCount = count;
    VK_CHECK(vkCreateQueryPool(ctx.device, &ci, nullptr, &pool_));
}

GpuTimer::~GpuTimer() {
    if (pool_) vkDestroyQueryPool(ctx_.device, pool_, nullptr);
}

void GpuTimer::reset(VkCommandBuffer cmd) {
    if (pool_) vkCmdResetQueryPool(cmd, pool_, 0, count_);
}

void GpuTimer::stamp(VkCommandBuffer cmd, uint32_t index, VkPipelineStageFlagBits stage) {
    if (pool_) vkCmdWriteTimestamp(cmd, stage, pool_, index);
}

double GpuTimer::elapsedNs(uint32_t from, uint32_t to) {
    if (!pool_) return 0.0;
    uint64_t t[2];
    VK_CHECK(vkGetQueryPoolResults(ctx_.device, pool_, from, 1, sizeof(uint64_t), &t[0], sizeof(uint64_t),
                                   VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    VK_CHECK(vkGetQueryPoolResults(ctx_.device, pool_, to, 1, sizeof(uint64_t), &t[1], sizeof(uint64_t),
                                   VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    return double(t[1] - t[0]) * double(ctx_.props.limits.timestampPeriod);
}

}  // namespace envlight::gpu
