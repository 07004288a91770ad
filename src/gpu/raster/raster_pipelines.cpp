#include "gpu/raster/raster_pipelines.h"

#include <iterator>
#include <array>
#include <string>
#include <vector>

#include "gpu/vk/pipelines.h"
#include "gpu/vk/vk_check.h"
#include "shared/raster_layout.h"

namespace envlight::gpu {

namespace {

VkRenderPass makeShadowPass(Context& ctx) {
    RenderPassDesc d;
    // Every layer drawn is cleared and redrawn: no initial layout to keep.
    d.attachments = {attachmentDescription(kShadowDepthFormat, VK_SAMPLE_COUNT_1_BIT, VK_ATTACHMENT_LOAD_OP_CLEAR,
                                           VK_ATTACHMENT_STORE_OP_STORE, VK_IMAGE_LAYOUT_UNDEFINED,
                                           VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL)};
    d.hasDepth = true;
    d.depth = {0, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    const VkPipelineStageFlags depthTests =
        VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    d.dependencies = {
        // Earlier shading passes read the map: finish before we overwrite it (write-after-read).
        subpassDependency(VK_SUBPASS_EXTERNAL, 0, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, 0, depthTests,
                          VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT),
        // The depth writes must be visible to the shading pass's fragment shader.
        subpassDependency(0, VK_SUBPASS_EXTERNAL, depthTests, VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                          VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT)};
    return createRenderPass(ctx, d);
}

VkRenderPass makeMainPass(Context& ctx, VkSampleCountFlagBits samples) {
    const bool msaa = samples != VK_SAMPLE_COUNT_1_BIT;
    RenderPassDesc d;
    d.attachments.push_back(attachmentDescription(
        kColorFormat, samples, VK_ATTACHMENT_LOAD_OP_CLEAR, msaa ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE,
        VK_IMAGE_LAYOUT_UNDEFINED, msaa ? VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL : VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL));
    d.attachments.push_back(attachmentDescription(kDepthFormat, samples, VK_ATTACHMENT_LOAD_OP_CLEAR,
                                                  VK_ATTACHMENT_STORE_OP_DONT_CARE, VK_IMAGE_LAYOUT_UNDEFINED,
                                                  VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL));
    if (msaa)
        d.attachments.push_back(attachmentDescription(kColorFormat, VK_SAMPLE_COUNT_1_BIT, VK_ATTACHMENT_LOAD_OP_DONT_CARE,
                                                      VK_ATTACHMENT_STORE_OP_STORE, VK_IMAGE_LAYOUT_UNDEFINED,
                                                      VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL));
    d.color = {{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL}};
    if (msaa) d.resolve = {{2, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL}};
    d.hasDepth = true;
    d.depth = {1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    d.dependencies = {
        // The previous frame's copy-out and attachment use end before this frame writes.
        subpassDependency(VK_SUBPASS_EXTERNAL, 0,
                          VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
                              VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                          VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                          VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                              VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                          VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT |
                              VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT),
        // The colour result is copied to the readback buffer.
        colorToTransferDependency()};
    return createRenderPass(ctx, d);
}

}  // namespace

RasterPipelines createRasterPipelines(Context& ctx, VkSampleCountFlagBits samples, bool bilinearBackground) {
    const VkSampleCountFlags supported =
        ctx.props.limits.framebufferColorSampleCounts & ctx.props.limits.framebufferDepthSampleCounts;
    if (!(supported & samples))
        throw VulkanError("device does not support " + std::to_string(int(samples)) + "x multisampling", VK_ERROR_FEATURE_NOT_PRESENT);
    VkFormatProperties fp, fpMain;
    vkGetPhysicalDeviceFormatProperties(ctx.physical, kShadowDepthFormat, &fp);
    vkGetPhysicalDeviceFormatProperties(ctx.physical, kDepthFormat, &fpMain);
    const VkFormatFeatureFlags need = VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT;
    if ((fp.optimalTilingFeatures & need) != need)
        throw VulkanError("device cannot render and sample D16_UNORM depth", VK_ERROR_FORMAT_NOT_SUPPORTED);
    if (!(fpMain.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT))
        throw VulkanError("device cannot render D32_SFLOAT depth", VK_ERROR_FORMAT_NOT_SUPPORTED);

    RasterPipelines p;
    p.samples = samples;
    try {
        p.linearDepthFilter = (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT) != 0;
        p.shadowPass = makeShadowPass(ctx);
        p.mainPass = makeMainPass(ctx, samples);
        p.depthRaw = createSampler(ctx, VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER,
                                 VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER, false);
        p.depthCompare = createSampler(ctx, p.linearDepthFilter ? VK_FILTER_LINEAR : VK_FILTER_NEAREST,
                                     VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER, true);
        // The background bilinear: at the viewer's field of view a map texel spans several pixels, so
        // nearest texels show as blocks. The map is magnified there, so no mip level is needed.
        p.env = createSampler(ctx, bilinearBackground ? VK_FILTER_LINEAR : VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_REPEAT, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, false);
        p.lut = createSampler(ctx, VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE);
        p.prefiltered = createSampler(ctx, VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_REPEAT,
                                      VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, false, VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE, 16.0f);

        const VkShaderStageFlags frag = VK_SHADER_STAGE_FRAGMENT_BIT;
        const VkDescriptorSetLayoutBinding b[] = {
            {kBindFrame, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT | frag, nullptr},
            {kBindLights, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, frag, nullptr},
            {kBindShadowDepth, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, frag, nullptr},
            {kBindShadowCompare, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, frag, nullptr},
            {kBindEnv, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, frag, nullptr},
            {kBindShadows, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, frag, nullptr},
            {kBindBrdfLut, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, frag, nullptr},
            {kBindPrefiltered, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, frag, nullptr},
            {kBindMapLists, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, frag, nullptr},
            {kBindSunDepth, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, frag, nullptr},
            {kBindSunCompare, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, frag, nullptr},
            {kBindGroundLit, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, frag, nullptr},
        };
        VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
        li.bindingCount = uint32_t(std::size(b));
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

        GraphicsPipelineDesc shadow;
        shadow.layout = p.shadowLayout;
        shadow.pass = p.shadowPass;
        shadow.shaders = {{VK_SHADER_STAGE_VERTEX_BIT, "shadow.vert"}};
        shadow.vertexStreams = 1;
        shadow.depthTest = shadow.depthWrite = true;
        shadow.depthCompare = VK_COMPARE_OP_LESS;
        shadow.depthBiasSlope = kShadowSlopeBias;
        shadow.color = false;
        p.shadow = createGraphicsPipeline(ctx, shadow);
        // Reversed Z: near = 1, far = 0, cleared to 0. A depth pre-pass (no fragment shader)
        // first, then the shading pass tests EQUAL: every pixel runs the light loop once,
        // whatever the overdraw (shade.vert's gl_Position is invariant, so both passes compute
        // the same depths).
        GraphicsPipelineDesc geometry;
        geometry.layout = p.shadeLayout;
        geometry.pass = p.mainPass;
        geometry.samples = samples;
        geometry.shaders = {{VK_SHADER_STAGE_VERTEX_BIT, "shade.vert"}};
        geometry.vertexStreams = 2;
        geometry.depthTest = geometry.depthWrite = true;
        geometry.depthCompare = VK_COMPARE_OP_GREATER;
        geometry.colorWrite = false;
        p.prepass = createGraphicsPipeline(ctx, geometry);
        geometry.shaders.push_back({VK_SHADER_STAGE_FRAGMENT_BIT, "shade.frag"});
        geometry.depthWrite = false;
        geometry.depthCompare = VK_COMPARE_OP_EQUAL;
        geometry.colorWrite = true;
        for (uint32_t mode : {kShadeHard, kShadeSoft, kShadeHardConcentratedSoft, kShadeSoftConcentrated})
            for (uint32_t single : {0u, 1u})
                for (uint32_t ground : {0u, 1u}) {
                    // shade.frag's kSoftShadows, kOneLightPerMap, kConcentratedLoop, kGroundDraw
                    const bool soft = mode == kShadeSoft || mode == kShadeSoftConcentrated;
                    const bool loop = mode == kShadeHardConcentratedSoft || mode == kShadeSoftConcentrated;
                    geometry.fragmentConstants = {soft, single, loop, ground};
                    p.shade[mode][single][ground] = createGraphicsPipeline(ctx, geometry);
                }
        GraphicsPipelineDesc background;
        background.layout = p.shadeLayout;
        background.pass = p.mainPass;
        background.samples = samples;
        background.shaders = {{VK_SHADER_STAGE_VERTEX_BIT, "background.vert"},
                              {VK_SHADER_STAGE_FRAGMENT_BIT, "background.frag"}};
        background.depthTest = true;
        background.depthCompare = VK_COMPARE_OP_GREATER_OR_EQUAL;
        p.background = createGraphicsPipeline(ctx, background);
    } catch (...) {
        destroyRasterPipelines(ctx, p);
        throw;
    }
    return p;
}

void destroyRasterPipelines(Context& ctx, RasterPipelines& p) {
    VkDevice d = ctx.device;
    for (VkPipeline x : {p.shadow, p.prepass, p.background})
        if (x) vkDestroyPipeline(d, x, nullptr);
    for (auto& modes : p.shade)
        for (auto& singles : modes)
            for (VkPipeline x : singles)
                if (x) vkDestroyPipeline(d, x, nullptr);
    for (VkPipelineLayout x : {p.shadowLayout, p.shadeLayout})
        if (x) vkDestroyPipelineLayout(d, x, nullptr);
    if (p.setLayout) vkDestroyDescriptorSetLayout(d, p.setLayout, nullptr);
    for (VkSampler x : {p.depthRaw, p.depthCompare, p.env, p.lut, p.prefiltered})
        if (x) vkDestroySampler(d, x, nullptr);
    for (VkRenderPass x : {p.shadowPass, p.mainPass})
        if (x) vkDestroyRenderPass(d, x, nullptr);
    p = RasterPipelines{};
}

}  // namespace envlight::gpu
