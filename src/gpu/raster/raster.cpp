#include "gpu/raster/raster.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/geometric.hpp>

#include "core/frame.h"
#include "core/render/brdf.h"
#include "gpu/raster/raster_impl.h"
#include "gpu/vk/shaders.h"
#include "gpu/vk/vk_check.h"

namespace envlight::gpu {

RasterRenderer::Impl::~Impl() {
    vkDeviceWaitIdle(ctx.device);
    destroyShadowArray(ctx, shadows.maps);
    destroyShadowArray(ctx, sun.maps);
    destroyFrameTargets(ctx, frame.targets);
    if (frame.pool) vkDestroyDescriptorPool(ctx.device, frame.pool, nullptr);
    destroyRasterPipelines(ctx, pipes);
}

void destroyFrameTargets(Context& ctx, FrameTargets& t) {
    if (t.framebuffer) vkDestroyFramebuffer(ctx.device, t.framebuffer, nullptr);
    t.framebuffer = VK_NULL_HANDLE;
    t.color.reset();
    t.depth.reset();
    t.resolve.reset();
    t.readback.reset();
}

void RasterRenderer::Impl::init() {
    // A context made with ContextOptions::needGraphics (the CLI's and the viewer's) has a
    // graphics + compute queue; one made for compute only may not: say so clearly.
    uint32_t nq = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(ctx.physical, &nq, nullptr);
    std::vector<VkQueueFamilyProperties> fams(nq);
    vkGetPhysicalDeviceQueueFamilyProperties(ctx.physical, &nq, fams.data());
    if (ctx.queueFamily >= nq || !(fams[ctx.queueFamily].queueFlags & VK_QUEUE_GRAPHICS_BIT))
        throw VulkanUnavailable("device " + ctx.info.name + ": the queue in use has no graphics support");
    if (opt.samples != 1 && opt.samples != 2 && opt.samples != 4 && opt.samples != 8)
        throw std::invalid_argument("multisample count must be 1, 2, 4 or 8");
    bool perSample = false;
    if (opt.pixelFilter == PixelFilter::Box) {
        opt.samples = std::max(opt.samples, 4);
        perSample = ctx.sampleRateShading;
        if (!perSample)
            notes.push_back("device " + ctx.info.name + " lacks sampleRateShading: the box pixel filter is " +
                            std::to_string(opt.samples) + "x MSAA, shaded once per pixel");
    }
    pipes = createRasterPipelines(ctx, VkSampleCountFlagBits(opt.samples), perSample, opt.bilinearBackground);
    const VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1},
                                          {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 3},
                                          {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 8}};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = 1;
    pi.poolSizeCount = 3;
    pi.pPoolSizes = sizes;
    VK_CHECK(vkCreateDescriptorPool(ctx.device, &pi, nullptr, &frame.pool));
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = frame.pool;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &pipes.setLayout;
    VK_CHECK(vkAllocateDescriptorSets(ctx.device, &ai, &frame.set));
    frame.ubo = OwnedBuffer(ctx, createBuffer(ctx, sizeof(RasterFrame), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryUse::Upload));
    // A black 1x1 background until setEnvironment(), and a 1x1 BRDF table until split-sum
    // needs the real one (prepareSplitSum).
    splitSum.brdfLut = uploadTexture(ctx, {&black1x1()});
    ground.lit = uploadTexture(ctx, {&black1x1(), &black1x1()}, true);
    uploadEnvironment(black1x1());
}

void RasterRenderer::Impl::prepareTargets() {
    FrameTargets& t = frame.targets;
    if (t.framebuffer && t.width == frame.camera.width && t.height == frame.camera.height) return;
    vkDeviceWaitIdle(ctx.device);
    destroyFrameTargets(ctx, t);
    t.width = frame.camera.width;
    t.height = frame.camera.height;
    const bool msaa = opt.samples > 1;
    ImageDesc c;
    c.format = kColorFormat;
    c.width = uint32_t(t.width);
    c.height = uint32_t(t.height);
    c.samples = VkSampleCountFlagBits(opt.samples);
    c.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | (msaa ? 0 : VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
    t.color = OwnedImage(ctx, createImage(ctx, c));
    ImageDesc d = c;
    d.format = kDepthFormat;
    d.aspect = VK_IMAGE_ASPECT_DEPTH_BIT;
    d.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
    t.depth = OwnedImage(ctx, createImage(ctx, d));
    std::vector<VkImageView> views = {t.color->view, t.depth->view};
    if (msaa) {
        ImageDesc r = c;
        r.samples = VK_SAMPLE_COUNT_1_BIT;
        r.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
        t.resolve = OwnedImage(ctx, createImage(ctx, r));
        views.push_back(t.resolve->view);
    }
    VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fi.renderPass = pipes.mainPass;
    fi.attachmentCount = uint32_t(views.size());
    fi.pAttachments = views.data();
    fi.width = uint32_t(t.width);
    fi.height = uint32_t(t.height);
    fi.layers = 1;
    VK_CHECK(vkCreateFramebuffer(ctx.device, &fi, nullptr, &t.framebuffer));
    t.readback = OwnedBuffer(ctx, createBuffer(ctx, VkDeviceSize(t.width) * VkDeviceSize(t.height) * 16,
                                               VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Readback));
}

void RasterRenderer::Impl::updateDescriptors() {
    if (!frame.descriptorsDirty) return;
    VkDescriptorBufferInfo frameInfo{frame.ubo->buffer, 0, sizeof(RasterFrame)};
    VkDescriptorImageInfo raw{pipes.depthRaw, shadows.maps.image->view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkDescriptorImageInfo cmp{pipes.depthCompare, shadows.maps.image->view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkDescriptorImageInfo tex{pipes.env, environment.texture->view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkDescriptorImageInfo lut{pipes.lut, splitSum.brdfLut->view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkDescriptorImageInfo pre{pipes.prefiltered, splitSum.prefiltered->view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    // Until the sun array exists (or where it does not fit), the ordinary maps stand in.
    const VkImageView sunView = sun.res && sun.maps.image ? sun.maps.image->view : shadows.maps.image->view;
    VkDescriptorImageInfo sunRaw{pipes.depthRaw, sunView, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkDescriptorImageInfo sunCmp{pipes.depthCompare, sunView, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkDescriptorImageInfo groundInfo{pipes.lut, ground.lit->view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkWriteDescriptorSet w[12];
    auto write = [&](uint32_t binding, VkDescriptorType type, const VkDescriptorBufferInfo* buffer,
                     const VkDescriptorImageInfo* image, const VkBufferView* texels = nullptr) {
        w[binding] = VkWriteDescriptorSet{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        w[binding].dstSet = frame.set;
        w[binding].dstBinding = binding;
        w[binding].descriptorCount = 1;
        w[binding].descriptorType = type;
        w[binding].pBufferInfo = buffer;
        w[binding].pImageInfo = image;
        w[binding].pTexelBufferView = texels;
    };
    write(kBindFrame, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, &frameInfo, nullptr);
    write(kBindLights, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, nullptr, nullptr, &shadows.lightBuffer->view);
    write(kBindShadowDepth, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, nullptr, &raw);
    write(kBindShadowCompare, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, nullptr, &cmp);
    write(kBindEnv, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, nullptr, &tex);
    write(kBindBrdfLut, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, nullptr, &lut);
    write(kBindPrefiltered, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, nullptr, &pre);
    write(kBindShadows, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, nullptr, nullptr, &shadows.shadowBuffer->view);
    write(kBindMapLists, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, nullptr, nullptr, &ground.mapLists->view);
    write(kBindSunDepth, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, nullptr, &sunRaw);
    write(kBindSunCompare, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, nullptr, &sunCmp);
    write(kBindGroundLit, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, nullptr, &groundInfo);
    vkUpdateDescriptorSets(ctx.device, 12, w, 0, nullptr);
    frame.descriptorsDirty = false;
}

// L_hi over its points (shade.frag discGgx, RASTER_HI_POINTS) for the draws whose GGX
// lobe is narrow next to the largest semi-axis a: alpha < 4 a. Broader lobes keep the point,
// whose error against the points falls as (a / alpha)^2.
void RasterRenderer::Impl::setDiscTaps(bool loop) {
    for (Draw& d : geometry.draws) {
        const float rough = d.material.baseColorRoughness.w, alpha = std::max(rough * rough, float(kMinAlpha));
        const bool narrow = loop && concentrated.hiDiscMax > 0.25f * alpha;
        d.material.metallic.z = narrow ? float(RASTER_HI_POINTS) : 0.0f;
    }
}

// Soft-shadow taps are spent per shadow map (tapsFor).
TapCounts RasterRenderer::Impl::tapCounts() const {
    return opt.softShadows ? tapsFor(int(shadows.groups.size()), opt.tapBudget > 0 ? opt.tapBudget : kDefaultTapBudget) : TapCounts{};
}

RasterFrame RasterRenderer::Impl::frameConstants(const TapCounts& taps) const {
    const Camera& c = frame.camera;
    const glm::dvec3 f = glm::normalize(c.target - c.eye);
    const glm::dvec3 r = glm::normalize(glm::cross(f, c.up));
    const glm::dvec3 u = glm::cross(r, f);
    const double t = std::tan(0.5 * c.fovYDegrees * kPi / 180.0);
    const double aspect = double(c.width) / double(c.height);
    // Depth range from the scene bounds; reversed Z (near -> 1) keeps float depth precise
    // over a near/far ratio of 1e-5.
    double farDist = 0;
    for (int k = 0; k < 8; ++k) {
        const glm::dvec3& lo = geometry.boundsMin, & hi = geometry.boundsMax;
        const glm::dvec3 p((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
        farDist = std::max(farDist, glm::length(p - c.eye));
    }
    farDist = farDist * 1.01 + 1e-6;
    const double nearDist = farDist * 1e-5;
    const glm::dmat4 view = glm::lookAtRH(c.eye, c.target, c.up);
    glm::dmat4 proj = glm::perspectiveRH_ZO(c.fovYDegrees * kPi / 180.0, aspect, farDist, nearDist);
    proj[1][1] *= -1.0;  // Vulkan's framebuffer is y-down: row 0 is the top of the image

    RasterFrame fr{};
    fr.viewProj = glm::mat4(proj * view);
    fr.eye = glm::vec4(glm::vec3(c.eye), 1);
    fr.camRight = glm::vec4(glm::vec3(r * (t * aspect)), 0);
    fr.camUp = glm::vec4(glm::vec3(u * t), 0);
    fr.camForward = glm::vec4(glm::vec3(f), 0);
    fr.viewportSize = glm::vec2(float(c.width), float(c.height));
    fr.viewportInvSize = glm::vec2(1.0f / float(c.width), 1.0f / float(c.height));
    uint32_t flags = 0;
    if (taps.soft) flags |= RASTER_FLAG_SOFT;
    if (!opt.shadows) flags |= RASTER_FLAG_NO_SHADOW;
    if (!opt.specular) flags |= RASTER_FLAG_NO_SPECULAR;
    // The ground's table (used where its draw says so) and where its records start.
    const GroundLitTable& gt = ground.table;
    fr.ground.tangent = glm::vec3(gt.tangent);
    fr.ground.firstRecord = float(ground.recordBase);
    fr.ground.bitangent = glm::vec3(gt.bitangent);
    fr.ground.normal = glm::vec3(gt.normal);
    fr.ground.irradiance = glm::vec3(gt.irradiance);
    std::copy_n(sun.kernel.begin(), std::min(sun.kernel.size(), std::size(fr.sunKernel)), fr.sunKernel);
    fr.splitSum.maxLod = splitSumOn() ? float(splitSum.levels - 1) : 0.0f;
    fr.splitSum.weightSlope = float(RASTER_SPLIT_SUM_SLOPE);
    fr.splitSum.lightSpacing = float(std::sqrt(4.0 * kPi / double(std::max<size_t>(lights.size(), 1))));
    fr.splitSum.weightOffset = float(RASTER_SPLIT_SUM_OFFSET);
    // The concentrated part's maps, in a loop of their own. Hard pipeline: PCSS for them (the
    // sun's edge is a penumbra a pixel or two wide that one hard tap renders as a step), with
    // blocker-search taps of their own; the soft pipeline keeps its counts. Either way their
    // filter is their kernel's RASTER_HI_POINTS points (shade.frag visibility; filterTaps < 2
    // there: one hard tap).
    TapCounts tc = taps;
    if (concentrated.loop) {
        if (!taps.soft) {
            tc.blocker = kConcentratedBlockerTaps;
            tc.filter = kConcentratedFilterTaps;
        }
        auto entry = [&](size_t e) -> uint32_t& { return fr.concentrated[e / 4][int(e % 4)]; };
        entry(RASTER_CONCENTRATED_COUNT) = uint32_t(concentrated.maps.size());
        for (size_t i = 0; i < concentrated.maps.size(); ++i) entry(RASTER_CONCENTRATED_FIRST + i) = concentrated.maps[i];
    }
    fr.counts = RasterCounts{uint32_t(shadows.groups.size()), uint32_t(tc.blocker), uint32_t(tc.filter), flags};
    // Blocker search / penumbra radius capped (pcssSearchCapTexels); slope bias 1 x the
    // receiver slope (the 2x2 footprint).
    const int res = shadows.res;
    fr.shadow = RasterShadowScale{float(res), float(pcssSearchCapTexels(res)), kSlopeBias, 1.0f / float(res)};
    // The sun maps, or where they did not fit the ordinary maps standing in (their records then
    // name the ordinary layers). Their slope bias is the ordinary maps' (shade.frag reads that one).
    const int sr = sun.res ? sun.res : shadows.res;
    fr.sunShadow = RasterShadowScale{float(sr), float(pcssSearchCapTexels(sr)), kSlopeBias, 1.0f / float(sr)};
    // Vogel (sunflower) disks: point k of n at radius sqrt((k + 1/2) / n), angle k x golden angle.
    auto vogel = [](int k, int n) {
        const double radius = std::sqrt((k + 0.5) / n), angle = k * 2.39996322972865332;
        return glm::vec2(float(radius * std::cos(angle)), float(radius * std::sin(angle)));
    };
    for (int k = 0; k < RASTER_MAX_TAPS; ++k) {
        const glm::vec2 blocker = k < tc.blocker ? vogel(k, tc.blocker) : glm::vec2(0.0f);
        const glm::vec2 filter = k < tc.filter ? vogel(k, tc.filter) : glm::vec2(0.0f);
        fr.taps[k] = RasterTap{blocker, filter};
    }
    return fr;
}

void RasterRenderer::Impl::recordShadingPass(VkCommandBuffer cmd, uint32_t mode) {
    VkClearValue clears[3]{};
    clears[0].color = {{0, 0, 0, 0}};
    clears[1].depthStencil = {0.0f, 0};  // reversed Z: 0 is the far plane
    const VkRect2D area{{0, 0}, {uint32_t(frame.targets.width), uint32_t(frame.targets.height)}};
    VkRenderPassBeginInfo bi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    bi.renderPass = pipes.mainPass;
    bi.framebuffer = frame.targets.framebuffer;
    bi.renderArea = area;
    bi.clearValueCount = opt.samples > 1 ? 3 : 2;
    bi.pClearValues = clears;
    vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
    const VkViewport vp{0, 0, float(frame.targets.width), float(frame.targets.height), 0, 1};
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &area);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipes.shadeLayout, 0, 1, &frame.set, 0, nullptr);
    const VkBuffer streams[2] = {geometry.positions->buffer, geometry.normals->buffer};
    const VkDeviceSize offsets[2] = {0, 0};
    vkCmdBindVertexBuffers(cmd, 0, 2, streams, offsets);
    vkCmdBindIndexBuffer(cmd, geometry.indices->buffer, 0, VK_INDEX_TYPE_UINT32);
    // Depth pre-pass: the nearest surface's depth, so the shading draws below run the light
    // loop once per pixel (EQUAL test) instead of once per covering triangle.
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipes.prepass);
    for (const Draw& d : geometry.draws) vkCmdDrawIndexed(cmd, d.indexCount, 1, d.firstIndex, 0, 0);
    const bool single = lights.size() == shadows.groups.size();  // groups keep their lights in order
    int bound = -1;
    for (size_t i = 0; i < geometry.draws.size(); ++i) {
        const Draw& d = geometry.draws[i];
        const int isGround = int(i) == ground.draw ? 1 : 0;
        if (isGround != bound) vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipes.shade[mode][single][isGround]);
        bound = isGround;
        vkCmdPushConstants(cmd, pipes.shadeLayout, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(RasterMaterial), &d.material);
        vkCmdDrawIndexed(cmd, d.indexCount, 1, d.firstIndex, 0, 0);
    }
    // Background last: the depth test drops it wherever geometry was drawn.
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipes.background);
    vkCmdDraw(cmd, 3, 1, 0, 0);
    vkCmdEndRenderPass(cmd);
}


// ----------------------------------------------------------------------------------------------

RasterRenderer::RasterRenderer(Context& ctx, const RasterOptions& options) : impl_(std::make_unique<Impl>(ctx, options)) {
    impl_->init();
}

RasterRenderer::~RasterRenderer() = default;

void RasterRenderer::setScene(const Scene& scene) { impl_->uploadScene(scene); }

void RasterRenderer::setEnvironment(const EnvMap& map) {
    if (map.width <= 0 || map.height <= 0 || map.rgb.size() != map.pixelCount() * 3)
        throw std::invalid_argument("environment map has no pixels");
    impl_->environment.map = map;
    impl_->shadows.radiusCache.clear();
    impl_->uploadEnvironment(map);
    // The penumbra sizes come from the map's energy, and the shadow rectangles are padded by
    // them (penumbraPad), so the maps are redrawn too (incremental mode: those whose pad moved).
    impl_->shadows.lightsDirty = impl_->shadows.dirty = true;
}

void RasterRenderer::setLights(const std::vector<Light>& lights) {
    if (lights.empty()) throw std::invalid_argument("no lights to render with");
    const uint32_t maxLayers = impl_->ctx.props.limits.maxImageArrayLayers;
    if (lights.size() > maxLayers)
        throw std::invalid_argument(std::to_string(lights.size()) + " lights exceed the device's " +
                                    std::to_string(maxLayers) + " shadow map layers (maxImageArrayLayers)");
    impl_->lights = lights;
    impl_->shadows.dirty = impl_->shadows.lightsDirty = true;
}

void RasterRenderer::setCamera(const Camera& camera) {
    const uint32_t maxDim = impl_->ctx.props.limits.maxImageDimension2D;
    if (camera.width <= 0 || camera.height <= 0 || uint32_t(camera.width) > maxDim || uint32_t(camera.height) > maxDim)
        throw std::invalid_argument("image size " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                                    " is outside 1.." + std::to_string(maxDim));
    impl_->frame.camera = camera;
    impl_->frame.haveCamera = true;
}

void RasterRenderer::setSoftShadows(bool soft) { impl_->opt.softShadows = soft; }
void RasterRenderer::setSplitSum(bool on) {
    if (impl_->opt.splitSum == on) return;
    impl_->opt.splitSum = on;
    impl_->shadows.lightsDirty = true;  // the lights' L_hi shares (the shadow maps stay)
    if (on && impl_->splitSum.stale && impl_->environment.map.width > 0) impl_->prepareSplitSum(impl_->environment.map);
}

const std::vector<std::string>& RasterRenderer::notes() const { return impl_->notes; }

RasterImage RasterRenderer::render() {
    Impl& m = *impl_;
    if (!m.geometry.loaded || m.lights.empty() || !m.frame.haveCamera)
        throw std::logic_error("RasterRenderer::render needs a scene, lights and a camera");
    // Shadow maps depend on the lights and the geometry only, never on the camera.
    const bool rebuildNow = m.shadows.dirty || !m.shadows.maps.image;
    if (m.shadows.lightsDirty || rebuildNow) m.groupLights();  // the shadow maps to draw
    if (rebuildNow) m.prepareShadows();
    if (m.shadows.lightsDirty || rebuildNow) m.uploadLights();
    m.prepareTargets();
    const TapCounts taps = m.tapCounts();
    const bool loop = m.concentrated.loop;
    // The concentrated loop's finer maps, drawn once per set of lights (and shadow pass).
    const bool sunNow = loop && m.sun.res && !m.sun.drawn;
    if (sunNow) m.prepareSunShadows(m.sun.res);
    // The soft pipeline runs where there are shadows to soften.
    const bool pcss = taps.soft && m.opt.shadows;
    m.uploadMapLists(pcss, loop ? m.concentrated.maps : std::vector<uint32_t>{});
    m.updateDescriptors();

    const RasterFrame frame = m.frameConstants(taps);
    uploadToBuffer(m.ctx, m.frame.ubo.get(), &frame, sizeof frame);

    VkCommandBuffer cmd = beginOneShot(m.ctx);
    m.timer.reset(cmd);
    if (rebuildNow || sunNow) {
        m.timer.stamp(cmd, kTsShadow0, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
        if (rebuildNow) m.recordShadowPass(cmd);
        if (sunNow) m.recordSunPass(cmd);
        m.timer.stamp(cmd, kTsShadow1, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
    }
    m.timer.stamp(cmd, kTsShade0, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
    const uint32_t mode = pcss ? (loop ? kShadeSoftConcentrated : kShadeSoft)
                          : loop ? kShadeHardConcentratedSoft
                                 : kShadeHard;
    m.setDiscTaps(loop);
    m.recordShadingPass(cmd, mode);
    m.timer.stamp(cmd, kTsShade1, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
    const FrameTargets& t = m.frame.targets;
    const Image& result = m.opt.samples > 1 ? t.resolve.get() : t.color.get();
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {uint32_t(t.width), uint32_t(t.height), 1};
    vkCmdCopyImageToBuffer(cmd, result.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, t.readback->buffer, 1, &region);
    VkBufferMemoryBarrier hb{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
    hb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    hb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    hb.srcQueueFamilyIndex = hb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    hb.buffer = t.readback->buffer;
    hb.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1, &hb, 0, nullptr);
    submitAndWait(m.ctx, cmd);

    stats_.shadowRebuilt = rebuildNow;
    stats_.shadowMapsDrawn = rebuildNow ? m.shadows.mapsDrawn : 0;
    stats_.shadowMs = rebuildNow || sunNow ? m.timer.elapsedNs(kTsShadow0, kTsShadow1) * 1e-6 : 0.0;
    stats_.sunMapsDrawn = sunNow ? m.sun.mapsDrawn : 0;
    stats_.sunResolution = loop && m.sun.res ? m.sun.res : 0;
    stats_.shadingMs = m.timer.elapsedNs(kTsShade0, kTsShade1) * 1e-6;
    stats_.shadowResolution = m.shadows.res;
    stats_.shadowMaps = int(m.shadows.groups.size());
    stats_.shadowLayers = int(m.shadows.maps.image->desc.layers);
    stats_.samples = m.opt.samples;
    stats_.sampleShading = m.pipes.sampleShading;
    stats_.blockerTaps = taps.blocker;
    stats_.filterTaps = taps.filter;
    stats_.soft = taps.soft;
    stats_.concentratedSoftMaps = mode == kShadeHardConcentratedSoft ? int(m.concentrated.maps.size()) : 0;
    stats_.oneTapMaps = pcss ? m.ground.oneTapListed : 0;
    stats_.shadowBytes = size_t(m.shadows.maps.image->allocSize) + (m.sun.maps.image ? size_t(m.sun.maps.image->allocSize) : 0);
    stats_.groundLookups = m.ground.tiles.lookups;
    stats_.groundLit = m.ground.tiles.lit;
    stats_.groundSkipped = m.ground.tiles.skipped;
    stats_.groundTable = m.ground.draw >= 0 && m.geometry.draws[size_t(m.ground.draw)].material.maps.y == RASTER_MAPS_TILES_TABLE;
    if (rebuildNow) ++shadowPasses_;
    m.shadows.dirty = false;

    RasterImage out;
    out.rgb.width = t.width;
    out.rgb.height = t.height;
    out.rgb.source = "raster";
    const size_t px = size_t(t.width) * size_t(t.height);
    std::vector<float> rgba(px * 4);
    readbackFromBuffer(m.ctx, t.readback.get(), rgba.data(), rgba.size() * sizeof(float));
    out.rgb.rgb.resize(px * 3);
    out.alpha.resize(px);
    for (size_t k = 0; k < px; ++k) {
        std::memcpy(&out.rgb.rgb[3 * k], &rgba[4 * k], 3 * sizeof(float));
        out.alpha[k] = rgba[4 * k + 3];
    }
    return out;
}

}  // namespace envlight::gpu
