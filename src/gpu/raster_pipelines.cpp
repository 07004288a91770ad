#include "gpu/raster_pipelines.h"

#include <array>
#include <string>
#include <vector>

#include "gpu/shaders.h"
#include "gpu/vk_check.h"
#include "shared/raster_layout.h"

namespace envlight::gpu {

namespace {

VkRenderPass makeShadowPass(Context& ctx) {
    VkAttachmentDescription depth{};
    depth.format = kDepthFormat;
    depth.samples = VK_SAMPLE_COUNT_1_BIT;
    depth.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depth.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    depth.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    depth.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    depth.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;  // every layer is cleared and redrawn
    depth.finalLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sub.pDepthStencilAttachment = &ref;
    std::array<VkSubpassDependency, 2> deps{};
    // Earlier shading passes read the map: finish before we overwrite it (write-after-read).
    deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
    deps[0].dstSubpass = 0;
    deps[0].srcStageMask = VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
    deps[0].srcAccessMask = 0;
    deps[0].dstStageMask = VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    deps[0].dstAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    // The depth writes must be visible to the shading pass's fragment shader.
    deps[1].srcSubpass = 0;
    deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
    deps[1].srcStageMask = VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    deps[1].srcAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    deps[1].dstStageMask = VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
    deps[1].dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
    VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    ci.attachmentCount = 1;
    ci.pAttachments = &depth;
    ci.subpassCount = 1;
    ci.pSubpasses = &sub;
    ci.dependencyCount = uint32_t(deps.size());
    ci.pDependencies = deps.data();
    VkRenderPass pass;
    VK_CHECK(vkCreateRenderPass(ctx.device, &ci, nullptr, &pass));
    return pass;
}

VkRenderPass makeMainPass(Context& ctx, VkSampleCountFlagBits samples) {
    const bool msaa = samples != VK_SAMPLE_COUNT_1_BIT;
    std::vector<VkAttachmentDescription> att(msaa ? 3 : 2);
    att[0].format = kColorFormat;
    att[0].samples = samples;
    att[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    att[0].storeOp = msaa ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE;
    att[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    att[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    att[0].finalLayout = msaa ? VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL : VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    att[1].format = kDepthFormat;
    att[1].samples = samples;
    att[1].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    att[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[1].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    att[1].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att[1].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    att[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    if (msaa) {
        att[2] = att[0];
        att[2].samples = VK_SAMPLE_COUNT_1_BIT;
        att[2].loadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
        att[2].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
        att[2].finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    }
    VkAttachmentReference color{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkAttachmentReference depth{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkAttachmentReference resolve{2, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sub.colorAttachmentCount = 1;
    sub.pColorAttachments = &color;
    sub.pResolveAttachments = msaa ? &resolve : nullptr;
    sub.pDepthStencilAttachment = &depth;
    std::array<VkSubpassDependency, 2> deps{};
    // The previous frame's copy-out and attachment use end before this frame writes.
    deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
    deps[0].dstSubpass = 0;
    deps[0].srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
                           VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    deps[0].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                           VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT |
                            VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    // The colour result is copied to the readback buffer.
    deps[1].srcSubpass = 0;
    deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
    deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    deps[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
    deps[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    ci.attachmentCount = uint32_t(att.size());
    ci.pAttachments = att.data();
    ci.subpassCount = 1;
    ci.pSubpasses = &sub;
    ci.dependencyCount = uint32_t(deps.size());
    ci.pDependencies = deps.data();
    VkRenderPass pass;
    VK_CHECK(vkCreateRenderPass(ctx.device, &ci, nullptr, &pass));
    return pass;
}

VkSampler makeSampler(Context& ctx, VkFilter filter, VkSamplerAddressMode u, VkSamplerAddressMode v, bool compare) {
    VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    si.magFilter = filter;
    si.minFilter = filter;
    si.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    si.addressModeU = u;
    si.addressModeV = v;
    si.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    si.compareEnable = compare ? VK_TRUE : VK_FALSE;
    si.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;  // lit when (receiver depth - bias) <= stored depth
    si.minLod = 0;
    si.maxLod = 0;
    si.borderColor = VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE;  // outside the map: depth 1, nothing in front
    VkSampler s;
    VK_CHECK(vkCreateSampler(ctx.device, &si, nullptr, &s));
    return s;
}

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

struct PipelineDesc {
    VkPipelineLayout layout;
    VkRenderPass pass;
    VkSampleCountFlagBits samples;
    std::vector<std::pair<VkShaderStageFlagBits, std::string>> shaders;
    uint32_t vertexStreams;  // vec3 streams: 0 (none), 1 (positions), 2 (positions, normals)
    VkCompareOp depthCompare;
    bool depthWrite;
    bool depthBias;
    bool color;             // the pass has a colour attachment
    bool colorWrite = true; // false: the attachment is left as it is (the depth pre-pass)
    int softShadows = -1;   // shade.frag's constant_id 0 (kSoftShadows): 0 or 1; -1: not set
};

VkPipeline makePipeline(Context& ctx, const PipelineDesc& d) {
    const VkBool32 soft = d.softShadows > 0 ? VK_TRUE : VK_FALSE;
    const VkSpecializationMapEntry entry{0, 0, sizeof(VkBool32)};
    const VkSpecializationInfo spec{1, &entry, sizeof soft, &soft};
    Stages stages{ctx, {}, {}};
    for (const auto& [stage, name] : d.shaders) stages.add(stage, name, d.softShadows >= 0 ? &spec : nullptr);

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
    rs.depthBiasEnable = d.depthBias ? VK_TRUE : VK_FALSE;
    rs.depthBiasConstantFactor = 0.0f;
    rs.depthBiasSlopeFactor = d.depthBias ? kShadowSlopeBias : 0.0f;
    VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = d.samples;
    VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = VK_TRUE;
    ds.depthWriteEnable = d.depthWrite ? VK_TRUE : VK_FALSE;
    ds.depthCompareOp = d.depthCompare;
    VkPipelineColorBlendAttachmentState blend{};
    blend.colorWriteMask = d.colorWrite ? VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT |
                                              VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT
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

}  // namespace

RasterPipelines createRasterPipelines(Context& ctx, VkSampleCountFlagBits samples) {
    const VkSampleCountFlags supported =
        ctx.props.limits.framebufferColorSampleCounts & ctx.props.limits.framebufferDepthSampleCounts;
    if (!(supported & samples))
        throw VulkanError("device does not support " + std::to_string(int(samples)) + "x multisampling", VK_ERROR_FEATURE_NOT_PRESENT);
    VkFormatProperties fp;
    vkGetPhysicalDeviceFormatProperties(ctx.physical, kDepthFormat, &fp);
    const VkFormatFeatureFlags need = VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT;
    if ((fp.optimalTilingFeatures & need) != need)
        throw VulkanError("device cannot render and sample D32_SFLOAT depth", VK_ERROR_FORMAT_NOT_SUPPORTED);

    RasterPipelines p;
    p.samples = samples;
    try {
        p.linearDepthFilter = (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT) != 0;
        p.shadowPass = makeShadowPass(ctx);
        p.mainPass = makeMainPass(ctx, samples);
        p.depthRaw = makeSampler(ctx, VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER,
                                 VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER, false);
        p.depthCompare = makeSampler(ctx, p.linearDepthFilter ? VK_FILTER_LINEAR : VK_FILTER_NEAREST,
                                     VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER, true);
        p.env = makeSampler(ctx, VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_REPEAT, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, false);

        const VkShaderStageFlags frag = VK_SHADER_STAGE_FRAGMENT_BIT;
        const VkDescriptorSetLayoutBinding b[] = {
            {kBindFrame, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT | frag, nullptr},
            {kBindLights, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, frag, nullptr},
            {kBindShadowDepth, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, frag, nullptr},
            {kBindShadowCompare, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, frag, nullptr},
            {kBindEnv, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, frag, nullptr},
            {kBindShadows, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, frag, nullptr},
        };
        VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
        li.bindingCount = 6;
        li.pBindings = b;
        VK_CHECK(vkCreateDescriptorSetLayout(ctx.device, &li, nullptr, &p.setLayout));

        VkPushConstantRange shadowPush{VK_SHADER_STAGE_VERTEX_BIT, 0, 64};
        VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
        pl.pushConstantRangeCount = 1;
        pl.pPushConstantRanges = &shadowPush;
        VK_CHECK(vkCreatePipelineLayout(ctx.device, &pl, nullptr, &p.shadowLayout));
        VkPushConstantRange shadePush{frag, 0, uint32_t(sizeof(RasterMaterial))};
        pl.setLayoutCount = 1;
        pl.pSetLayouts = &p.setLayout;
        pl.pPushConstantRanges = &shadePush;
        VK_CHECK(vkCreatePipelineLayout(ctx.device, &pl, nullptr, &p.shadeLayout));

        p.shadow = makePipeline(ctx, {p.shadowLayout, p.shadowPass, VK_SAMPLE_COUNT_1_BIT,
                                      {{VK_SHADER_STAGE_VERTEX_BIT, "shadow.vert"}}, 1, VK_COMPARE_OP_LESS, true, true, false});
        // Reversed Z: near = 1, far = 0, cleared to 0. A depth pre-pass (no fragment shader)
        // first, then the shading pass tests EQUAL: every pixel runs the light loop once,
        // whatever the overdraw (shade.vert's gl_Position is invariant, so both passes compute
        // the same depths).
        p.prepass = makePipeline(ctx, {p.shadeLayout, p.mainPass, samples, {{VK_SHADER_STAGE_VERTEX_BIT, "shade.vert"}},
                                       2, VK_COMPARE_OP_GREATER, true, false, true, false});
        for (int soft : {0, 1})
            (soft ? p.shadeSoft : p.shade) =
                makePipeline(ctx, {p.shadeLayout, p.mainPass, samples,
                                   {{VK_SHADER_STAGE_VERTEX_BIT, "shade.vert"}, {VK_SHADER_STAGE_FRAGMENT_BIT, "shade.frag"}},
                                   2, VK_COMPARE_OP_EQUAL, false, false, true, true, soft});
        p.background = makePipeline(ctx, {p.shadeLayout, p.mainPass, samples,
                                          {{VK_SHADER_STAGE_VERTEX_BIT, "background.vert"},
                                           {VK_SHADER_STAGE_FRAGMENT_BIT, "background.frag"}},
                                          0, VK_COMPARE_OP_GREATER_OR_EQUAL, false, false, true});
    } catch (...) {
        destroyRasterPipelines(ctx, p);
        throw;
    }
    return p;
}

void destroyRasterPipelines(Context& ctx, RasterPipelines& p) {
    VkDevice d = ctx.device;
    for (VkPipeline x : {p.shadow, p.prepass, p.shade, p.shadeSoft, p.background})
        if (x) vkDestroyPipeline(d, x, nullptr);
    for (VkPipelineLayout x : {p.shadowLayout, p.shadeLayout})
        if (x) vkDestroyPipelineLayout(d, x, nullptr);
    if (p.setLayout) vkDestroyDescriptorSetLayout(d, p.setLayout, nullptr);
    for (VkSampler x : {p.depthRaw, p.depthCompare, p.env})
        if (x) vkDestroySampler(d, x, nullptr);
    for (VkRenderPass x : {p.shadowPass, p.mainPass})
        if (x) vkDestroyRenderPass(d, x, nullptr);
    p = RasterPipelines{};
}

}  // namespace envlight::gpu
