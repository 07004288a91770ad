// Textured rectangles inside the Dear ImGui pass. ImGui 1.86's Vulkan backend binds only its
// font atlas ("User texture binding ... not supported"), so the rendered scene and the map
// thumbnail are drawn by our own small pipeline from ImGui draw callbacks: the callback draws
// the quad with the clip rectangle of its place in the draw list, then ImGui's state is reset
// (ImDrawCallback_ResetRenderState). Textures are RGBA8 with display-encoded (sRGB) bytes,
// written by the host into a persistently mapped staging buffer and copied before the pass.
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

#include <imgui.h>

#include "gpu/vk/images.h"
#include "gpu/vk/resources.h"

namespace envlight::view {

class QuadRenderer {
public:
    // pass: the render pass (subpass 0) the quads are drawn in, with one colour attachment.
    QuadRenderer(gpu::Context& ctx, VkRenderPass pass);
    ~QuadRenderer();
    QuadRenderer(const QuadRenderer&) = delete;
    QuadRenderer& operator=(const QuadRenderer&) = delete;

    // nearest: texels by the nearest pixel centre, for the scene: at 1:1 the same image as
    // bilinear, at 1/D resolution its pixels as blocks of about D x D (exactly where D divides
    // the window), as a viewport's pixel size shows them, instead of filtered (and on lavapipe a
    // nearest full-window draw is cheaper than a bilinear one); else bilinear
    // (the thumbnail, scaled to fit).
    int createTexture(bool nearest);
    // Where to write width x height RGBA8 pixels (row-major, row 0 at the top) for texture id;
    // the copy is recorded by the next recordUploads(). (Re)allocates for a new size, so call it
    // only when the previous frame has completed (the viewer keeps one frame in flight).
    uint8_t* stage(int id, int width, int height);
    bool ready(int id) const { return textures_[size_t(id)].uploaded; }
    // Uploaded, or staged and uploaded before this frame's pass: drawable this frame.
    bool hasImage(int id) const { return textures_[size_t(id)].uploaded || textures_[size_t(id)].pending; }
    int width(int id) const { return textures_[size_t(id)].width; }
    int height(int id) const { return textures_[size_t(id)].height; }

    // Outside any render pass: staged pixels -> images, ready for sampling.
    void recordUploads(VkCommandBuffer cmd);
    // Queues texture id (uv0..uv1) into screen rectangle p0..p1 of `list` (ImGui coordinates).
    void draw(ImDrawList* list, int id, ImVec2 p0, ImVec2 p1, ImVec2 uv0 = {0, 0}, ImVec2 uv1 = {1, 1});
    // Around ImGui_ImplVulkan_RenderDrawData: the command buffer and framebuffer the callbacks use.
    void beginPass(VkCommandBuffer cmd, VkExtent2D framebuffer, ImVec2 displaySize);
    void endFrame();  // forgets this frame's queued draws

private:
    struct Texture {
        gpu::OwnedImage image;
        gpu::OwnedBuffer staging;
        VkDescriptorSet set = VK_NULL_HANDLE;
        VkSampler sampler = VK_NULL_HANDLE;
        int width = 0, height = 0;
        bool pending = false, uploaded = false;
    };
    struct Draw {
        QuadRenderer* owner;
        int texture;
        ImVec2 p0, p1, uv0, uv1;
    };
    static void callback(const ImDrawList* list, const ImDrawCmd* cmd);
    void record(const Draw& d, const ImVec4& clip);

    gpu::Context& ctx_;
    VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkPipeline pipeline_ = VK_NULL_HANDLE;
    VkSampler linear_ = VK_NULL_HANDLE, nearest_ = VK_NULL_HANDLE;
    std::vector<Texture> textures_;
    std::deque<Draw> draws_;  // stable addresses: ImGui keeps pointers until the frame is drawn
    VkCommandBuffer cmd_ = VK_NULL_HANDLE;
    VkExtent2D fb_{0, 0};
    ImVec2 display_{1, 1};
    static constexpr int kMaxTextures = 8;
};

}  // namespace envlight::view
