#include "gpu/vk/swapchain.h"

#include <algorithm>
#include <cstdio>

#include "gpu/vk/vk_check.h"

namespace envlight::gpu {

namespace {

VkSurfaceFormatKHR chooseFormat(VkPhysicalDevice physical, VkSurfaceKHR surface) {
    uint32_t n = 0;
    VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface, &n, nullptr));
    std::vector<VkSurfaceFormatKHR> formats(n);
    if (n) VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface, &n, formats.data()));
    if (formats.empty()) throw VulkanUnavailable("the window surface offers no image formats");
    // UNORM first: the bytes we write are already sRGB-encoded.
    for (VkFormat want : {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM})
        for (const VkSurfaceFormatKHR& f : formats)
            if (f.format == want && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) return f;
    return formats[0];
}

VkPresentModeKHR choosePresentMode(VkPhysicalDevice physical, VkSurfaceKHR surface) {
    uint32_t n = 0;
    VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(physical, surface, &n, nullptr));
    std::vector<VkPresentModeKHR> modes(n);
    if (n) VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(physical, surface, &n, modes.data()));
    // Mailbox: no tearing, and presenting never waits for a vertical blank, so a frame's time is
    // our work rather than the display's; FIFO (always supported) otherwise.
    if (std::find(modes.begin(), modes.end(), VK_PRESENT_MODE_MAILBOX_KHR) != modes.end())
        return VK_PRESENT_MODE_MAILBOX_KHR;
    return VK_PRESENT_MODE_FIFO_KHR;
}

}  // namespace

Swapchain::Swapchain(Context& ctx, VkSurfaceKHR surface, VkImageUsageFlags extraUsage) : ctx_(ctx), surface_(surface) {
    VkBool32 present = VK_FALSE;
    VK_CHECK(vkGetPhysicalDeviceSurfaceSupportKHR(ctx.physical, ctx.queueFamily, surface, &present));
    if (!present) {
        vkDestroySurfaceKHR(ctx.instance, surface, nullptr);
        throw VulkanUnavailable("device " + ctx.info.name + " cannot present to this window (queue family " +
                                std::to_string(ctx.queueFamily) + ")");
    }
    format_ = chooseFormat(ctx.physical, surface);
    presentMode_ = choosePresentMode(ctx.physical, surface);
    VkSurfaceCapabilitiesKHR caps;
    VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(ctx.physical, surface, &caps));
    usage_ = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | (extraUsage & caps.supportedUsageFlags);
    if ((extraUsage & caps.supportedUsageFlags) != extraUsage)
        std::fprintf(stderr, "envlight: note: the window surface does not support image usage 0x%x (screenshots off)\n",
                     unsigned(extraUsage & ~caps.supportedUsageFlags));
}

Swapchain::~Swapchain() {
    vkDeviceWaitIdle(ctx_.device);
    destroyImages();
    if (swapchain_) vkDestroySwapchainKHR(ctx_.device, swapchain_, nullptr);
    for (VkSemaphore s : renderDone_) vkDestroySemaphore(ctx_.device, s, nullptr);
    vkDestroySurfaceKHR(ctx_.instance, surface_, nullptr);
}

bool Swapchain::bgr() const {
    return format_.format == VK_FORMAT_B8G8R8A8_UNORM || format_.format == VK_FORMAT_B8G8R8A8_SRGB;
}

void Swapchain::setRenderPass(VkRenderPass pass) { pass_ = pass; }

void Swapchain::destroyImages() {
    for (VkFramebuffer f : framebuffers_) vkDestroyFramebuffer(ctx_.device, f, nullptr);
    for (VkImageView v : views_) vkDestroyImageView(ctx_.device, v, nullptr);
    framebuffers_.clear();
    views_.clear();
    images_.clear();  // owned by the swapchain
}

bool Swapchain::recreate(uint32_t width, uint32_t height) {
    // Everything that used the old images (the last frame, its present) must be done.
    VK_CHECK(vkDeviceWaitIdle(ctx_.device));
    destroyImages();
    VkSurfaceCapabilitiesKHR caps;
    VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(ctx_.physical, surface_, &caps));
    VkExtent2D e = caps.currentExtent;
    if (e.width == UINT32_MAX) {  // the surface takes the swapchain's size
        e.width = std::clamp(width, caps.minImageExtent.width, caps.maxImageExtent.width);
        e.height = std::clamp(height, caps.minImageExtent.height, caps.maxImageExtent.height);
    }
    if (e.width == 0 || e.height == 0 || width == 0 || height == 0) {
        // Minimised: a zero-sized swapchain is invalid; keep none until the window comes back.
        if (swapchain_) vkDestroySwapchainKHR(ctx_.device, swapchain_, nullptr);
        swapchain_ = VK_NULL_HANDLE;
        extent_ = {0, 0};
        return false;
    }
    minImages_ = std::max(2u, caps.minImageCount);
    uint32_t count = minImages_ + 1;
    if (caps.maxImageCount) count = std::min(count, caps.maxImageCount);

    VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    ci.surface = surface_;
    ci.minImageCount = count;
    ci.imageFormat = format_.format;
    ci.imageColorSpace = format_.colorSpace;
    ci.imageExtent = e;
    ci.imageArrayLayers = 1;
    ci.imageUsage = usage_;
    ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    ci.preTransform = (caps.supportedTransforms & VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR)
                          ? VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR
                          : caps.currentTransform;
    ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    for (VkCompositeAlphaFlagBitsKHR a : {VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR, VK_COMPOSITE_ALPHA_INHERIT_BIT_KHR,
                                          VK_COMPOSITE_ALPHA_PRE_MULTIPLIED_BIT_KHR, VK_COMPOSITE_ALPHA_POST_MULTIPLIED_BIT_KHR})
        if (caps.supportedCompositeAlpha & a) {
            ci.compositeAlpha = a;
            break;
        }
    ci.presentMode = presentMode_;
    ci.clipped = VK_TRUE;
    ci.oldSwapchain = swapchain_;  // lets the driver hand over resources; destroyed right after
    VkSwapchainKHR created = VK_NULL_HANDLE;
    VK_CHECK(vkCreateSwapchainKHR(ctx_.device, &ci, nullptr, &created));
    if (swapchain_) vkDestroySwapchainKHR(ctx_.device, swapchain_, nullptr);
    swapchain_ = created;
    extent_ = e;

    uint32_t n = 0;
    VK_CHECK(vkGetSwapchainImagesKHR(ctx_.device, swapchain_, &n, nullptr));
    images_.resize(n);
    VK_CHECK(vkGetSwapchainImagesKHR(ctx_.device, swapchain_, &n, images_.data()));
    while (renderDone_.size() < n) {
        VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        VkSemaphore s;
        VK_CHECK(vkCreateSemaphore(ctx_.device, &si, nullptr, &s));
        renderDone_.push_back(s);
    }
    for (VkImage img : images_) {
        VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        vi.image = img;
        vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
        vi.format = format_.format;
        vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkImageView v;
        VK_CHECK(vkCreateImageView(ctx_.device, &vi, nullptr, &v));
        views_.push_back(v);
        if (pass_) {
            VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
            fi.renderPass = pass_;
            fi.attachmentCount = 1;
            fi.pAttachments = &views_.back();
            fi.width = e.width;
            fi.height = e.height;
            fi.layers = 1;
            VkFramebuffer f;
            VK_CHECK(vkCreateFramebuffer(ctx_.device, &fi, nullptr, &f));
            framebuffers_.push_back(f);
        }
    }
    return true;
}

Swapchain::Status Swapchain::acquire(VkSemaphore acquired, uint32_t& index) {
    const VkResult r = vkAcquireNextImageKHR(ctx_.device, swapchain_, UINT64_MAX, acquired, VK_NULL_HANDLE, &index);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) return Status::OutOfDate;
    if (r == VK_SUBOPTIMAL_KHR) return Status::Suboptimal;
    VK_CHECK(r);
    return Status::Ok;
}

Swapchain::Status Swapchain::present(uint32_t index, VkSemaphore renderDoneSemaphore) {
    VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    pi.waitSemaphoreCount = 1;
    pi.pWaitSemaphores = &renderDoneSemaphore;
    pi.swapchainCount = 1;
    pi.pSwapchains = &swapchain_;
    pi.pImageIndices = &index;
    const VkResult r = vkQueuePresentKHR(ctx_.queue, &pi);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) return Status::OutOfDate;
    if (r == VK_SUBOPTIMAL_KHR) return Status::Suboptimal;
    VK_CHECK(r);
    return Status::Ok;
}

void recordSwapchainReadback(VkCommandBuffer cmd, VkImage image, VkExtent2D extent, VkBuffer buffer) {
    VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    b.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    b.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    b.oldLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0,
                         nullptr, 0, nullptr, 1, &b);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {extent.width, extent.height, 1};
    vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer, 1, &region);
    // Back to presentable; the host reads the buffer after the frame's fence.
    b.srcAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    b.dstAccessMask = 0;
    b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    b.newLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    VkBufferMemoryBarrier hb{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
    hb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    hb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    hb.srcQueueFamilyIndex = hb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    hb.buffer = buffer;
    hb.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT | VK_PIPELINE_STAGE_HOST_BIT,
                         0, 0, nullptr, 1, &hb, 1, &b);
}

}  // namespace envlight::gpu
