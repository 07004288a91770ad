// A window's VkSurfaceKHR and its swapchain: format and present-mode choice, (re)creation on
// resize, image views and framebuffers for one render pass, acquire/present with the
// out-of-date / suboptimal cases reported instead of thrown, and read-back of a presented image
// (screenshots). The surface itself is created by the window system (GLFW) and handed over.
#pragma once

#include <cstdint>
#include <vector>

#include "gpu/vk/device.h"

namespace envlight::gpu {

class Swapchain {
public:
    // Takes ownership of `surface`. Throws VulkanUnavailable if the context's queue family
    // cannot present to it. usage is added to COLOR_ATTACHMENT (e.g. TRANSFER_SRC for
    // screenshots; dropped with a note where the surface does not support it).
    Swapchain(Context& ctx, VkSurfaceKHR surface, VkImageUsageFlags extraUsage = 0);
    ~Swapchain();
    Swapchain(const Swapchain&) = delete;
    Swapchain& operator=(const Swapchain&) = delete;

    // The format is fixed for the surface's lifetime: an 8-bit UNORM one where offered (the
    // viewer writes sRGB-encoded bytes itself, and Dear ImGui's colours are sRGB values too).
    VkFormat format() const { return format_.format; }
    // Framebuffers are (re)made for this render pass on every recreate().
    void setRenderPass(VkRenderPass pass);

    // (Re)creates the swapchain for a framebuffer of width x height pixels (clamped to what
    // the surface allows). Returns false, keeping nothing, while the surface has a zero extent
    // (minimised window): the caller skips rendering until it is restored.
    bool recreate(uint32_t width, uint32_t height);
    bool valid() const { return swapchain_ != VK_NULL_HANDLE; }

    enum class Status { Ok, Suboptimal, OutOfDate };
    // Ok and Suboptimal give an image (and signal `acquired`); OutOfDate gives none.
    Status acquire(VkSemaphore acquired, uint32_t& index);
    // Suboptimal / OutOfDate: the image was (or could not be) presented; recreate before the next.
    Status present(uint32_t index, VkSemaphore renderDone);

    VkExtent2D extent() const { return extent_; }
    uint32_t imageCount() const { return uint32_t(images_.size()); }
    uint32_t minImageCount() const { return minImages_; }
    VkImage image(uint32_t i) const { return images_[i]; }
    VkFramebuffer framebuffer(uint32_t i) const { return framebuffers_[i]; }
    // One semaphore per image for "rendering done, may present": a present's wait can outlive
    // the frame fence, so a semaphore is reused only when its image comes round again.
    VkSemaphore renderDone(uint32_t i) const { return renderDone_[i]; }
    bool canReadBack() const { return usage_ & VK_IMAGE_USAGE_TRANSFER_SRC_BIT; }
    // BGRA formats need a swizzle when read back as RGB.
    bool bgr() const;

private:
    void destroyImages();
    Context& ctx_;
    VkSurfaceKHR surface_ = VK_NULL_HANDLE;
    VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
    VkSurfaceFormatKHR format_{};
    VkPresentModeKHR presentMode_ = VK_PRESENT_MODE_FIFO_KHR;
    VkImageUsageFlags usage_ = 0;
    VkRenderPass pass_ = VK_NULL_HANDLE;
    VkExtent2D extent_{0, 0};
    uint32_t minImages_ = 2;
    std::vector<VkImage> images_;
    std::vector<VkImageView> views_;
    std::vector<VkFramebuffer> framebuffers_;
    std::vector<VkSemaphore> renderDone_;
};

// Records: the presentable image (in PRESENT_SRC layout after a render pass) copied into
// `buffer` (tightly packed 4 bytes per pixel), then back to PRESENT_SRC.
void recordSwapchainReadback(VkCommandBuffer cmd, VkImage image, VkExtent2D extent, VkBuffer buffer);

}  // namespace envlight::gpu
