// The raster renderer's fixed Vulkan objects: render passes, descriptor layout, samplers and
// the graphics pipelines (shadow depth, depth pre-pass, shading with hard or soft shadows, background). Created once per renderer.
#pragma once

#include "gpu/vk/device.h"

namespace envlight::gpu {

constexpr VkFormat kColorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;  // linear HDR + geometry alpha
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;           // the main pass
// Shadow maps: 16-bit depth (every device can render and sample it). Half the bytes of D32
// per texel: the shading pass's compare fetches are faster on llvmpipe and the maps take half
// the memory, while `bench render`'s errors do not move. One step is 2^-16 of the map's depth range,
// which the constant bias covers (raster_shadows.cpp).
constexpr VkFormat kShadowDepthFormat = VK_FORMAT_D16_UNORM;

// Rasterisation depth bias of the shadow pass (in addition to the receiver-side bias of
// shade.frag): the slope term adds one texel's worth of the caster's own depth slope; the
// constant term is negligible for float depth (2^(e-23) units) and kept at 0.
constexpr float kShadowSlopeBias = 1.0f;

struct RasterPipelines {
    VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
    VkRenderPass shadowPass = VK_NULL_HANDLE;  // one D16 attachment: a layer of the shadow array
    VkRenderPass mainPass = VK_NULL_HANDLE;    // colour + depth (+ resolve when multisampled)
    VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
    VkPipelineLayout shadowLayout = VK_NULL_HANDLE, shadeLayout = VK_NULL_HANDLE;
    VkPipeline shadow = VK_NULL_HANDLE, prepass = VK_NULL_HANDLE, background = VK_NULL_HANDLE;
    // [mode][single][ground]: RasterShadeMode; shadow groups / one light per map; the other
    // draws / the ground's (its tiles and table).
    VkPipeline shade[4][2][2] = {};
    VkSampler depthRaw = VK_NULL_HANDLE;      // nearest, for the blocker search
    VkSampler depthCompare = VK_NULL_HANDLE;  // LESS_OR_EQUAL, bilinear where the format allows
    VkSampler env = VK_NULL_HANDLE;           // bilinear (or nearest), repeat in phi, clamp in theta (background.frag)
    VkSampler lut = VK_NULL_HANDLE;           // linear, clamped: the split-sum BRDF table
    VkSampler prefiltered = VK_NULL_HANDLE;   // trilinear, repeat in phi, clamp in theta
    bool linearDepthFilter = false;
};

// The shading pipelines' shadow variants: one PCF tap per map; PCSS for every map; one tap per
// map but PCSS for the maps of the map's concentrated part (RasterOptions::softConcentrated);
// PCSS for every map, the concentrated part's in a loop of their own. The concentrated loop
// (shade.frag) also gives those maps' lights their L_hi ellipse for narrow lobes.
enum RasterShadeMode : uint32_t { kShadeHard = 0, kShadeSoft = 1, kShadeHardConcentratedSoft = 2, kShadeSoftConcentrated = 3 };

// Descriptor bindings of setLayout (shade.frag, background.frag).
enum RasterBinding : uint32_t {
    kBindFrame = 0,
    kBindLights = 1,
    kBindShadowDepth = 2,
    kBindShadowCompare = 3,
    kBindEnv = 4,
    kBindShadows = 5,
    kBindBrdfLut = 6,
    kBindPrefiltered = 7,
    kBindMapLists = 8,
    kBindSunDepth = 9,    // the concentrated part's finer maps (raster_impl.h SunShadowState), raw
    kBindSunCompare = 10,  // and through the compare sampler
    kBindGroundLit = 11,   // the ground's table (core/render/ground_lit.h), 2 layers: L_hi, L_lo
};

// samples: 1 or a count the device supports for colour and depth attachments (else VulkanError).
// bilinearBackground false: the background's nearest texel.
RasterPipelines createRasterPipelines(Context& ctx, VkSampleCountFlagBits samples, bool bilinearBackground = true);
void destroyRasterPipelines(Context& ctx, RasterPipelines& p);

}  // namespace envlight::gpu
