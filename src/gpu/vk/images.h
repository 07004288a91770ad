// Images (textures, attachments, layered shadow maps) and their memory, with the same budget
// accounting as buffers (resources.h): lavapipe over-commits instead of failing, so every
// allocation is checked against our share of the heap and against maxMemoryAllocationSize.
#pragma once

#include <cstdint>

#include "gpu/vk/device.h"
#include "gpu/vk/resources.h"  // Owned

namespace envlight::gpu {

struct ImageDesc {
    VkFormat format = VK_FORMAT_UNDEFINED;
    uint32_t width = 1, height = 1, layers = 1;
    uint32_t mipLevels = 1;  // the default view and imageBarrier cover them all
    VkImageUsageFlags usage = 0;
    VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
    VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT;
    // The default view: 2D for one layer, 2D array for several.
    bool arrayView = false;
};

struct Image {
    VkImage image = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;  // all layers
    ImageDesc desc;
    uint32_t heap = 0;
    VkDeviceSize allocSize = 0;
};

// Device-local memory. Throws VulkanError (VK_ERROR_OUT_OF_DEVICE_MEMORY) when over budget.
Image createImage(Context& ctx, const ImageDesc& desc);
void destroyImage(Context& ctx, Image& image);
// Bytes createImage would charge for desc (the driver's memory requirements), without keeping
// anything; for choosing sizes that fit.
VkDeviceSize imageMemorySize(Context& ctx, const ImageDesc& desc);

// A 2D view of one layer (for a framebuffer per shadow layer). The caller destroys it.
VkImageView createLayerView(Context& ctx, const Image& image, uint32_t layer);

// Layout transition + memory dependency for all layers of the image.
void imageBarrier(VkCommandBuffer cmd, const Image& image, VkImageLayout from, VkImageLayout to,
                  VkPipelineStageFlags srcStage, VkAccessFlags srcAccess, VkPipelineStageFlags dstStage,
                  VkAccessFlags dstAccess);

// RAII owner (moves only), like OwnedBuffer (resources.h).
using OwnedImage = Owned<Image, destroyImage, &Image::image>;

}  // namespace envlight::gpu
