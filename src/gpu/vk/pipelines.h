// Graphics pipelines, render passes and samplers: the one builder every graphics user shares
// (the raster renderer's raster_pipelines.cpp, the viewer's display and quads). Plain structs
// in, Vulkan handles out; every helper takes the device it works on.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "gpu/vk/device.h"

namespace envlight::gpu {

struct GraphicsPipelineDesc {
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkRenderPass pass = VK_NULL_HANDLE;  // subpass 0
    VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
    std::vector<std::pair<VkShaderStageFlagBits, std::string>> shaders;  // embedded shader names
    uint32_t vertexStreams = 0;  // vec3 streams, one binding each: 0 (none), 1 (positions), 2 (+ normals)
    bool depthTest = false;
    VkCompareOp depthCompare = VK_COMPARE_OP_ALWAYS;
    bool depthWrite = false;
    float depthBiasSlope = 0;  // rasterisation slope-scaled depth bias (0: none)
    bool color = true;         // the subpass has one colour attachment
    bool colorWrite = true;    // false: the attachment is left as it is (a depth pre-pass)
    // Fragment-shader specialization: constant_id k = fragmentConstants[k] (VkBool32 or uint).
    std::vector<uint32_t> fragmentConstants;
};

// Triangle lists, no culling (two-sided), dynamic viewport and scissor, no blending.
VkPipeline createGraphicsPipeline(Context& ctx, const GraphicsPipelineDesc& desc);

// One attachment without stencil.
VkAttachmentDescription attachmentDescription(VkFormat format, VkSampleCountFlagBits samples, VkAttachmentLoadOp load,
                                              VkAttachmentStoreOp store, VkImageLayout initial, VkImageLayout final);

// A dependency between a subpass and the outside of the pass (or another subpass), no flags.
VkSubpassDependency subpassDependency(uint32_t src, uint32_t dst, VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
                                      VkPipelineStageFlags dstStage, VkAccessFlags dstAccess);

// The pass's colour writes finish before a transfer reads the image (a readback or screenshot copy).
VkSubpassDependency colorToTransferDependency();

// A render pass of one subpass (colour attachments, optional depth and resolve references).
struct RenderPassDesc {
    std::vector<VkAttachmentDescription> attachments;
    std::vector<VkAttachmentReference> color, resolve;  // resolve: empty or one per colour
    bool hasDepth = false;
    VkAttachmentReference depth{};
    std::vector<VkSubpassDependency> dependencies;
};
VkRenderPass createRenderPass(Context& ctx, const RenderPassDesc& desc);

// maxLod > 0: linear between mip levels up to maxLod (else one level).
VkSampler createSampler(Context& ctx, VkFilter filter, VkSamplerAddressMode u, VkSamplerAddressMode v,
                        bool compare = false, VkBorderColor border = VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE,
                        float maxLod = 0.0f);

}  // namespace envlight::gpu
