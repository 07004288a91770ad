#include "app/view/quads.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "gpu/vk/pipelines.h"
#include "gpu/vk/vk_check.h"

namespace envlight::view {

namespace {

struct QuadPush {
    float rect[4];  // NDC x0, y0, x1, y1
    float uv[4];
};

}  // namespace

QuadRenderer::QuadRenderer(gpu::Context& ctx, VkRenderPass pass) : ctx_(ctx) {
    VkDescriptorSetLayoutBinding b{};
    b.binding = 0;
    b.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    b.descriptorCount = 1;
    b.stageFlags = VK_SHADER_STAGE_FRAGMENT_BIT;
    VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    li.bindingCount = 1;
    li.pBindings = &b;
    VK_CHECK(vkCreateDescriptorSetLayout(ctx.device, &li, nullptr, &setLayout_));
    const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, kMaxTextures};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = kMaxTextures;
    pi.poolSizeCount = 1;
    pi.pPoolSizes = &size;
    VK_CHECK(vkCreateDescriptorPool(ctx.device, &pi, nullptr, &pool_));
    const VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(QuadPush)};
    VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pl.setLayoutCount = 1;
    pl.pSetLayouts = &setLayout_;
    pl.pushConstantRangeCount = 1;
    pl.pPushConstantRanges = &push;
    VK_CHECK(vkCreatePipelineLayout(ctx.device, &pl, nullptr, &layout_));
    gpu::GraphicsPipelineDesc d;
    d.layout = layout_;
    d.pass = pass;
    d.shaders = {{VK_SHADER_STAGE_VERTEX_BIT, "view_quad.vert"}, {VK_SHADER_STAGE_FRAGMENT_BIT, "view_quad.frag"}};
    pipeline_ = gpu::createGraphicsPipeline(ctx, d);
    linear_ = gpu::createSampler(ctx, VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
                                 VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE);
    nearest_ = gpu::createSampler(ctx, VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
                                  VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE);
    textures_.reserve(kMaxTextures);
}

QuadRenderer::~QuadRenderer() {
    vkDeviceWaitIdle(ctx_.device);
    textures_.clear();
    vkDestroySampler(ctx_.device, linear_, nullptr);
    vkDestroySampler(ctx_.device, nearest_, nullptr);
    vkDestroyPipeline(ctx_.device, pipeline_, nullptr);
    vkDestroyPipelineLayout(ctx_.device, layout_, nullptr);
    vkDestroyDescriptorPool(ctx_.device, pool_, nullptr);
    vkDestroyDescriptorSetLayout(ctx_.device, setLayout_, nullptr);
}

int QuadRenderer::createTexture(bool nearest) {
    if (textures_.size() >= size_t(kMaxTextures)) throw std::logic_error("QuadRenderer: too many textures");
    Texture t;
    t.sampler = nearest ? nearest_ : linear_;
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = pool_;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &setLayout_;
    VK_CHECK(vkAllocateDescriptorSets(ctx_.device, &ai, &t.set));
    textures_.push_back(std::move(t));
    return int(textures_.size()) - 1;
}

uint8_t* QuadRenderer::stage(int id, int width, int height) {
    Texture& t = textures_.at(size_t(id));
    if (width <= 0 || height <= 0) throw std::logic_error("QuadRenderer::stage: empty image");
    if (t.width != width || t.height != height) {
        t.image.reset();
        t.staging.reset();
        gpu::ImageDesc d;
        d.format = VK_FORMAT_R8G8B8A8_UNORM;
        d.width = uint32_t(width);
        d.height = uint32_t(height);
        d.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
        t.image = gpu::OwnedImage(ctx_, gpu::createImage(ctx_, d));
        t.staging = gpu::OwnedBuffer(ctx_, gpu::createBuffer(ctx_, VkDeviceSize(width) * VkDeviceSize(height) * 4,
                                                              VK_BUFFER_USAGE_TRANSFER_SRC_BIT, gpu::MemoryUse::Upload));
        if (!t.staging->mapped) throw gpu::VulkanError("staging buffer is not host-visible");
        VkDescriptorImageInfo ii{t.sampler, t.image->view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
        VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        w.dstSet = t.set;
        w.dstBinding = 0;
        w.descriptorCount = 1;
        w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        w.pImageInfo = &ii;
        vkUpdateDescriptorSets(ctx_.device, 1, &w, 0, nullptr);
        t.width = width;
        t.height = height;
        t.uploaded = false;
    }
    t.pending = true;
    return static_cast<uint8_t*>(t.staging->mapped);
}

void QuadRenderer::recordUploads(VkCommandBuffer cmd) {
    for (Texture& t : textures_) {
        if (!t.pending) continue;
        // The whole image is rewritten: its old contents (UNDEFINED) need not be kept.
        gpu::imageBarrier(cmd, t.image.get(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                          VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT,
                          VK_ACCESS_TRANSFER_WRITE_BIT);
        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {uint32_t(t.width), uint32_t(t.height), 1};
        vkCmdCopyBufferToImage(cmd, t.staging->buffer, t.image->image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
        gpu::imageBarrier(cmd, t.image.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                          VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
        t.pending = false;
        t.uploaded = true;
    }
}

void QuadRenderer::draw(ImDrawList* list, int id, ImVec2 p0, ImVec2 p1, ImVec2 uv0, ImVec2 uv1) {
    if (!hasImage(id)) return;
    draws_.push_back(Draw{this, id, p0, p1, uv0, uv1});
    list->AddCallback(callback, &draws_.back());
    list->AddCallback(ImDrawCallback_ResetRenderState, nullptr);
}

void QuadRenderer::beginPass(VkCommandBuffer cmd, VkExtent2D framebuffer, ImVec2 displaySize) {
    cmd_ = cmd;
    fb_ = framebuffer;
    display_ = ImVec2(std::max(displaySize.x, 1.0f), std::max(displaySize.y, 1.0f));
}

void QuadRenderer::endFrame() {
    draws_.clear();
    cmd_ = VK_NULL_HANDLE;
}

void QuadRenderer::callback(const ImDrawList*, const ImDrawCmd* cmd) {
    const Draw* d = static_cast<const Draw*>(cmd->UserCallbackData);
    d->owner->record(*d, cmd->ClipRect);
}

void QuadRenderer::record(const Draw& d, const ImVec4& clip) {
    const Texture& t = textures_[size_t(d.texture)];
    if (!cmd_ || !t.uploaded) return;
    const float sx = float(fb_.width) / display_.x, sy = float(fb_.height) / display_.y;
    const float x0 = std::clamp(clip.x * sx, 0.0f, float(fb_.width)), y0 = std::clamp(clip.y * sy, 0.0f, float(fb_.height));
    const float x1 = std::clamp(clip.z * sx, 0.0f, float(fb_.width)), y1 = std::clamp(clip.w * sy, 0.0f, float(fb_.height));
    if (x1 <= x0 || y1 <= y0) return;
    const VkRect2D scissor{{int32_t(x0), int32_t(y0)}, {uint32_t(std::ceil(x1) - int32_t(x0)), uint32_t(std::ceil(y1) - int32_t(y0))}};
    const VkViewport vp{0, 0, float(fb_.width), float(fb_.height), 0, 1};
    QuadPush q{};
    q.rect[0] = 2 * d.p0.x / display_.x - 1;
    q.rect[1] = 2 * d.p0.y / display_.y - 1;  // Vulkan NDC: y = -1 is the top
    q.rect[2] = 2 * d.p1.x / display_.x - 1;
    q.rect[3] = 2 * d.p1.y / display_.y - 1;
    q.uv[0] = d.uv0.x, q.uv[1] = d.uv0.y, q.uv[2] = d.uv1.x, q.uv[3] = d.uv1.y;
    vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
    vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &t.set, 0, nullptr);
    vkCmdSetViewport(cmd_, 0, 1, &vp);
    vkCmdSetScissor(cmd_, 0, 1, &scissor);
    vkCmdPushConstants(cmd_, layout_, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof q, &q);
    vkCmdDraw(cmd_, 6, 1, 0, 0);
}

}  // namespace envlight::view
