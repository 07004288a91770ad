#include "gpu/vk/pipelines.h"

#include "gpu/vk/shaders.h"
#include "gpu/vk/vk_check.h"

namespace envlight::gpu {

namespace {

struct Stages {
    Context& ctx;
    std::vector<VkShaderModule> modules;
    std::vector<VkPipelineShaderStageCreateInfo> info;
    void add(VkShaderStageFlagBits stage, const std::string& name, const VkSpecializationInfo* spec) {
        modules.push_back(createShaderModule(ctx, name));
        VkPipelineShaderStageCreateInfo s{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
        s.stage = stage;
        s.module = modules.back();
        s.pName = "main";
        s.pSpecializationInfo = stage == VK_SHADER_STAGE_FRAGMENT_BIT ? spec : nullptr;
        info.push_back(s);
    }
    ~Stages() {
        for (VkShaderModule m : modules) vkDestroyShaderModule(ctx.device, m, nullptr);
    }
};

}  // namespace

VkPipeline createGraphicsPipeline(Context& ctx, const GraphicsPipelineDesc& d) {
    std::vector<VkSpecializationMapEntry> entries;
    for (uint32_t k = 0; k < d.fragmentConstants.size(); ++k) entries.push_back({k, k * 4, 4});
    const VkSpecializationInfo spec{uint32_t(entries.size()), entries.data(), d.fragmentConstants.size() * 4,
                                    d.fragmentConstants.data()};
    Stages stages{ctx, {}, {}};
    for (const auto& [stage, name] : d.shaders) stages.add(stage, name, entries.empty() ? nullptr : &spec);

    std::vector<VkVertexInputBindingDescription> bindings;
    std::vector<VkVertexInputAttributeDescription> attrs;
    for (uint32_t s = 0; s < d.vertexStreams; ++s) {
        bindings.push_back({s, 12, VK_VERTEX_INPUT_RATE_VERTEX});
        attrs.push_back({s, s, VK_FORMAT_R32G32B32_SFLOAT, 0});
    }
    VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vi.vertexBindingDescriptionCount = uint32_t(bindings.size());
    vi.pVertexBindingDescriptions = bindings.data();
    vi.vertexAttributeDescriptionCount = uint32_t(attrs.size());
    vi.pVertexAttributeDescriptions = attrs.data();
    VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vp.viewportCount = 1;
    vp.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = VK_CULL_MODE_NONE;  // two-sided: meshes with any winding cast and receive
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.lineWidth = 1.0f;
    rs.depthBiasEnable = d.depthBiasSlope != 0 ? VK_TRUE : VK_FALSE;
    rs.depthBiasSlopeFactor = d.depthBiasSlope;
    VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = d.samples;
    VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = d.depthTest ? VK_TRUE : VK_FALSE;
    ds.depthWriteEnable = d.depthWrite ? VK_TRUE : VK_FALSE;
    ds.depthCompareOp = d.depthCompare;
    VkPipelineColorBlendAttachmentState blend{};
    blend.colorWriteMask = d.colorWrite ? VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT |
                                              VK_COLOR_COMPONENT_A_BIT
                                        : 0;
    VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cb.attachmentCount = d.color ? 1 : 0;
    cb.pAttachments = &blend;
    const VkDynamicState dyn[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dy.dynamicStateCount = 2;
    dy.pDynamicStates = dyn;

    VkGraphicsPipelineCreateInfo pi{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    pi.stageCount = uint32_t(stages.info.size());
    pi.pStages = stages.info.data();
    pi.pVertexInputState = &vi;
    pi.pInputAssemblyState = &ia;
    pi.pViewportState = &vp;
    pi.pRasterizationState = &rs;
    pi.pMultisampleState = &ms;
    pi.pDepthStencilState = &ds;
    pi.pColorBlendState = d.color ? &cb : nullptr;
    pi.pDynamicState = &dy;
    pi.layout = d.layout;
    pi.renderPass = d.pass;
    pi.subpass = 0;
    VkPipeline p;
    VK_CHECK(vkCreateGraphicsPipelines(ctx.device, VK_NULL_HANDLE, 1, &pi, nullptr, &p));
    return p;
}

VkAttachmentDescription attachmentDescription(VkFormat format, VkSampleCountFlagBits samples, VkAttachmentLoadOp load,
                                              VkAttachmentStoreOp store, VkImageLayout initial, VkImageLayout final) {
    // No stencil: its load and store are don't-care.
    return {0, format, samples, load, store, VK_ATTACHMENT_LOAD_OP_DONT_CARE, VK_ATTACHMENT_STORE_OP_DONT_CARE, initial,
            final};
}

VkSubpassDependency subpassDependency(uint32_t src, uint32_t dst, VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
                                      VkPipelineStageFlags dstStage, VkAccessFlags dstAccess) {
    return {src, dst, srcStage, dstStage, srcAccess, dstAccess, 0};
}

VkSubpassDependency colorToTransferDependency() {
    return subpassDependency(0, VK_SUBPASS_EXTERNAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                             VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                             VK_ACCESS_TRANSFER_READ_BIT);
}

VkRenderPass createRenderPass(Context& ctx, const RenderPassDesc& d) {
    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sub.colorAttachmentCount = uint32_t(d.color.size());
    sub.pColorAttachments = d.color.data();
    sub.pResolveAttachments = d.resolve.empty() ? nullptr : d.resolve.data();
    sub.pDepthStencilAttachment = d.hasDepth ? &d.depth : nullptr;
    VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    ci.attachmentCount = uint32_t(d.attachments.size());
    ci.pAttachments = d.attachments.data();
    ci.subpassCount = 1;
    ci.pSubpasses = &sub;
    ci.dependencyCount = uint32_t(d.dependencies.size());
    ci.pDependencies = d.dependencies.data();
    VkRenderPass pass;
    VK_CHECK(vkCreateRenderPass(ctx.device, &ci, nullptr, &pass));
    return pass;
}

VkSampler createSampler(Context& ctx, VkFilter filter, VkSamplerAddressMode u, VkSamplerAddressMode v, bool compare,
                        VkBorderColor border, float maxLod) {
    VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    si.magFilter = filter;
    si.minFilter = filter;
    si.mipmapMode = maxLod > 0 ? VK_SAMPLER_MIPMAP_MODE_LINEAR : VK_SAMPLER_MIPMAP_MODE_NEAREST;
    si.addressModeU = u;
    si.addressModeV = v;
    si.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    si.compareEnable = compare ? VK_TRUE : VK_FALSE;
    si.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;  // shadow maps: lit when (receiver depth - bias) <= stored depth
    si.minLod = 0;
    si.maxLod = maxLod;
    si.borderColor = border;  // shadow maps: outside the map depth 1, nothing in front
    VkSampler s;
    VK_CHECK(vkCreateSampler(ctx.device, &si, nullptr, &s));
    return s;
}

}  // namespace envlight::gpu
