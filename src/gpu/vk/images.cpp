#include "gpu/vk/images.h"

#include <string>

#include "gpu/vk/resources.h"
#include "gpu/vk/vk_check.h"

namespace envlight::gpu {

namespace {

std::string mib(VkDeviceSize b) { return std::to_string((b + (1u << 20) - 1) >> 20) + " MiB"; }

VkImageCreateInfo imageInfo(const ImageDesc& d) {
    VkImageCreateInfo ci{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    ci.imageType = VK_IMAGE_TYPE_2D;
    ci.format = d.format;
    ci.extent = {d.width, d.height, 1};
    ci.mipLevels = d.mipLevels;
    ci.arrayLayers = d.layers;
    ci.samples = d.samples;
    ci.tiling = VK_IMAGE_TILING_OPTIMAL;
    ci.usage = d.usage;
    ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    ci.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    return ci;
}

int deviceLocalType(const Context& ctx, uint32_t bits) {
    for (uint32_t i = 0; i < ctx.memory.memoryTypeCount; ++i)
        if ((bits & (1u << i)) && (ctx.memory.memoryTypes[i].propertyFlags & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT))
            return int(i);
    for (uint32_t i = 0; i < ctx.memory.memoryTypeCount; ++i)
        if (bits & (1u << i)) return int(i);
    throw VulkanError("no memory type fits the image");
}

VkImageView makeView(Context& ctx, const Image& img, VkImageViewType type, uint32_t layer, uint32_t count) {
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = img.image;
    vi.viewType = type;
    vi.format = img.desc.format;
    vi.subresourceRange = {img.desc.aspect, 0, img.desc.mipLevels, layer, count};
    VkImageView view;
    VK_CHECK(vkCreateImageView(ctx.device, &vi, nullptr, &view));
    return view;
}

}  // namespace

VkDeviceSize imageMemorySize(Context& ctx, const ImageDesc& desc) {
    const VkImageCreateInfo ci = imageInfo(desc);
    VkImage image;
    VK_CHECK(vkCreateImage(ctx.device, &ci, nullptr, &image));
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(ctx.device, image, &req);
    vkDestroyImage(ctx.device, image, nullptr);
    return req.size;
}

Image createImage(Context& ctx, const ImageDesc& desc) {
    Image img;
    img.desc = desc;
    const VkImageCreateInfo ci = imageInfo(desc);
    VK_CHECK(vkCreateImage(ctx.device, &ci, nullptr, &img.image));
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(ctx.device, img.image, &req);
    const int type = deviceLocalType(ctx, req.memoryTypeBits);
    img.heap = ctx.memory.memoryTypes[type].heapIndex;
    const VkDeviceSize heapSize = ctx.memory.memoryHeaps[img.heap].size;
    const VkDeviceSize budget = VkDeviceSize(double(heapSize) * kHeapBudgetFraction);
    std::unique_lock<std::mutex> heapLock(ctx.heapMutex);  // from the budget check to the charge (device.h)
    if ((ctx.maxAllocation && req.size > ctx.maxAllocation) || ctx.heapUsed[img.heap] + req.size > budget) {
        vkDestroyImage(ctx.device, img.image, nullptr);
        throw VulkanError("out of device memory: an image of " + mib(req.size) + " would exceed the budget of heap " +
                              std::to_string(img.heap) + " (" + mib(ctx.heapUsed[img.heap]) + " in use of " +
                              mib(budget) + ") or maxMemoryAllocationSize",
                          VK_ERROR_OUT_OF_DEVICE_MEMORY);
    }
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = uint32_t(type);
    const VkResult r = vkAllocateMemory(ctx.device, &ai, nullptr, &img.memory);
    if (r != VK_SUCCESS) {
        vkDestroyImage(ctx.device, img.image, nullptr);
        throwVkError(r, "vkAllocateMemory(image)", __FILE__, __LINE__);
    }
    ctx.heapUsed[img.heap] += req.size;
    heapLock.unlock();
    img.allocSize = req.size;
    try {
        VK_CHECK(vkBindImageMemory(ctx.device, img.image, img.memory, 0));
        const bool array = desc.arrayView || desc.layers > 1;
        img.view = makeView(ctx, img, array ? VK_IMAGE_VIEW_TYPE_2D_ARRAY : VK_IMAGE_VIEW_TYPE_2D, 0, desc.layers);
    } catch (...) {
        destroyImage(ctx, img);
        throw;
    }
    return img;
}

void destroyImage(Context& ctx, Image& img) {
    if (img.view) vkDestroyImageView(ctx.device, img.view, nullptr);
    if (img.image) vkDestroyImage(ctx.device, img.image, nullptr);
    freeDeviceMemory(ctx, img.memory, img.heap, img.allocSize);
    img = Image{};
}

VkImageView createLayerView(Context& ctx, const Image& image, uint32_t layer) {
    return makeView(ctx, image, VK_IMAGE_VIEW_TYPE_2D, layer, 1);
}

void imageBarrier(VkCommandBuffer cmd, const Image& image, VkImageLayout from, VkImageLayout to,
                  VkPipelineStageFlags srcStage, VkAccessFlags srcAccess, VkPipelineStageFlags dstStage,
                  VkAccessFlags dstAccess) {
    // Every layer and mip level; no queue family ownership transfer.
    const VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER,
                                 nullptr,
                                 srcAccess,
                                 dstAccess,
                                 from,
                                 to,
                                 VK_QUEUE_FAMILY_IGNORED,
                                 VK_QUEUE_FAMILY_IGNORED,
                                 image.image,
                                 {image.desc.aspect, 0, image.desc.mipLevels, 0, image.desc.layers}};
    vkCmdPipelineBarrier(cmd, srcStage, dstStage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

}  // namespace envlight::gpu
