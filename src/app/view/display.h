// The window's presentation: swapchain (gpu/vk/swapchain.h), the one render pass everything on
// screen is drawn in (Dear ImGui and our textured quads), the frame's command buffer and
// synchronisation, and screenshots read back from the presented image.
//
// One frame in flight: the renderer behind the scene image is synchronous (RasterRenderer waits
// for its own submission), so a second frame in flight would buy nothing, while one keeps the
// staging memory of the textures simple (rewritten only after the previous frame's fence).
#pragma once

#include <memory>

#include "app/view/quads.h"
#include "app/view/window.h"
#include "core/io/image_io.h"
#include "gpu/vk/swapchain.h"

namespace envlight::view {

class Display {
public:
    // Creates the surface, swapchain, render pass and the Dear ImGui context with its GLFW and
    // Vulkan backends (and their fonts).
    Display(gpu::Context& ctx, Window& window);
    ~Display();
    Display(const Display&) = delete;
    Display& operator=(const Display&) = delete;

    // Follows the framebuffer size (resize, minimise, restore) and recreates the swapchain when
    // it changed or went out of date. false: nothing can be shown now (a zero-size framebuffer).
    bool prepare();
    // Waits for the previous frame; staging memory (QuadRenderer::stage) is free after this.
    void waitPreviousFrame();
    // Starts the Dear ImGui frame (after prepare() returned true).
    void beginUi();
    // Ends the Dear ImGui frame, records texture uploads, the pass and the UI, submits and
    // presents. With `screenshot`, the presented image is read back into it (RGB). Returns false
    // when the frame could not be shown (the swapchain went out of date; recreated next time).
    bool endFrame(Rgb8Image* screenshot = nullptr);

    QuadRenderer& quads() { return *quads_; }
    VkExtent2D extent() const { return swapchain_->extent(); }
    bool canScreenshot() const { return swapchain_->canReadBack(); }
    int recreations() const { return recreations_; }

private:
    void createRenderPass();
    void initImGui();
    gpu::Context& ctx_;
    Window& window_;
    std::unique_ptr<gpu::Swapchain> swapchain_;
    VkRenderPass pass_ = VK_NULL_HANDLE;
    VkCommandPool pool_ = VK_NULL_HANDLE;
    VkCommandBuffer cmd_ = VK_NULL_HANDLE;
    VkFence fence_ = VK_NULL_HANDLE;
    VkSemaphore acquired_ = VK_NULL_HANDLE;
    VkDescriptorPool imguiPool_ = VK_NULL_HANDLE;
    std::unique_ptr<QuadRenderer> quads_;
    gpu::OwnedBuffer readback_;
    int fbWidth_ = 0, fbHeight_ = 0;
    bool outOfDate_ = true;
    int recreations_ = 0;
    bool imguiVulkan_ = false, imguiGlfw_ = false;
};

}  // namespace envlight::view
