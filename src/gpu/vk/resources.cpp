#include "gpu/vk/resources.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "gpu/vk/vk_check.h"

namespace envlight::gpu {

static int findMemoryType(const Context& ctx, uint32_t bits, VkMemoryPropertyFlags want, VkMemoryPropertyFlags avoid) {
    for (uint32_t i = 0; i < ctx.memory.memoryTypeCount; ++i) {
        const auto f = ctx.memory.memoryTypes[i].propertyFlags;
        if ((bits & (1u << i)) && (f & want) == want && !(f & avoid)) return int(i);
    }
    return -1;
}

static int chooseMemoryType(const Context& ctx, uint32_t bits, MemoryUse use) {
    const auto DL = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, HV = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT,
               HC = VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, CA = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
    int t = -1;
    switch (use) {
        case MemoryUse::Device:
            // Unified memory (lavapipe, integrated GPUs): device-local and host-visible at once.
            if (ctx.info.type == VK_PHYSICAL_DEVICE_TYPE_CPU || ctx.info.type == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU)
                t = findMemoryType(ctx, bits, DL | HV | HC, 0);
            if (t < 0) t = findMemoryType(ctx, bits, DL, 0);
            break;
        case MemoryUse::Upload:
            t = findMemoryType(ctx, bits, HV | HC, 0);
            break;
        case MemoryUse::Readback:
            t = findMemoryType(ctx, bits, HV | CA, 0);
            if (t < 0) t = findMemoryType(ctx, bits, HV | HC, 0);
            break;
    }
    if (t < 0) t = findMemoryType(ctx, bits, 0, 0);
    if (t < 0) throw VulkanError("no memory type fits the buffer");
    return t;
}

static std::string mib(VkDeviceSize b) { return std::to_string((b + (1u << 20) - 1) >> 20) + " MiB"; }

VkDeviceSize deviceBudgetLeft(const Context& ctx) {
    VkDeviceSize best = 0;
    for (uint32_t h = 0; h < ctx.memory.memoryHeapCount; ++h) {
        if (!(ctx.memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)) continue;
        const VkDeviceSize budget = VkDeviceSize(double(ctx.memory.memoryHeaps[h].size) * kHeapBudgetFraction);
        std::lock_guard<std::mutex> lock(ctx.heapMutex);
        const VkDeviceSize used = ctx.heapUsed[h];
        best = std::max(best, budget > used ? budget - used : 0);
    }
    return best;
}

Buffer createBuffer(Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use) {
    Buffer b;
    b.size = size;
    size = std::max<VkDeviceSize>(size, 16);
    if (ctx.maxAllocation && size > ctx.maxAllocation)
        throw VulkanError("buffer of " + mib(size) + " exceeds the device's maxMemoryAllocationSize (" +
                              mib(ctx.maxAllocation) + ")",
                          VK_ERROR_OUT_OF_DEVICE_MEMORY);
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bi.size = size;
    bi.usage = usage;
    bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VK_CHECK(vkCreateBuffer(ctx.device, &bi, nullptr, &b.buffer));
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(ctx.device, b.buffer, &req);
    const int type = chooseMemoryType(ctx, req.memoryTypeBits, use);
    b.heap = ctx.memory.memoryTypes[type].heapIndex;
    const VkDeviceSize heapSize = ctx.memory.memoryHeaps[b.heap].size;
    const VkDeviceSize budget = VkDeviceSize(double(heapSize) * kHeapBudgetFraction);
    std::unique_lock<std::mutex> heapLock(ctx.heapMutex);  // from the budget check to the charge
    if (ctx.heapUsed[b.heap] + req.size > budget) {
        vkDestroyBuffer(ctx.device, b.buffer, nullptr);
        throw VulkanError("out of device memory: " + mib(req.size) + " more would exceed the budget of heap " +
                              std::to_string(b.heap) + " (" + mib(ctx.heapUsed[b.heap]) + " in use of " + mib(budget) +
                              ", heap " + mib(heapSize) + ")",
                          VK_ERROR_OUT_OF_DEVICE_MEMORY);
    }
    VkMemoryAllocateFlagsInfo flags{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO};
    flags.flags = VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT;
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    if (usage & VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT) ai.pNext = &flags;
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = uint32_t(type);
    const VkResult r = vkAllocateMemory(ctx.device, &ai, nullptr, &b.memory);
    if (r != VK_SUCCESS) {
        vkDestroyBuffer(ctx.device, b.buffer, nullptr);
        VK_CHECK(r);
    }
    ctx.heapUsed[b.heap] += req.size;
    heapLock.unlock();
    b.allocSize = req.size;
    VK_CHECK(vkBindBufferMemory(ctx.device, b.buffer, b.memory, 0));
    const auto f = ctx.memory.memoryTypes[type].propertyFlags;
    if (f & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) {
        VK_CHECK(vkMapMemory(ctx.device, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped));
        b.coherent = f & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    }
    if (usage & VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT) {
        VkBufferDeviceAddressInfo dai{VK_STRUCTURE_TYPE_BUFFER_DEVICE_ADDRESS_INFO};
        dai.buffer = b.buffer;
        b.address = vkGetBufferDeviceAddress(ctx.device, &dai);
    }
    return b;
}

uint32_t texelBytes(VkFormat format) {
    switch (format) {
    case VK_FORMAT_R32_UINT: return 4;
    case VK_FORMAT_R32G32B32A32_UINT: return 16;
    default: throw std::logic_error("createTexelBuffer: unsupported texel format " + std::to_string(int(format)));
    }
}

Buffer createTexelBuffer(Context& ctx, VkDeviceSize size, VkFormat format, VkBufferUsageFlags usage, MemoryUse use) {
    const VkDeviceSize bytes = texelBytes(format);
    const VkDeviceSize texels = (std::max<VkDeviceSize>(size, 16) + bytes - 1) / bytes;
    if (texels > ctx.props.limits.maxTexelBufferElements)
        throw VulkanError("texel buffer of " + std::to_string(texels) + " texels exceeds the device's maxTexelBufferElements (" +
                              std::to_string(ctx.props.limits.maxTexelBufferElements) + ")",
                          VK_ERROR_OUT_OF_DEVICE_MEMORY);
    Buffer b = createBuffer(ctx, texels * bytes, usage | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT, use);
    b.size = size;
    VkBufferViewCreateInfo vi{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
    vi.buffer = b.buffer;
    vi.format = format;
    vi.range = VK_WHOLE_SIZE;
    const VkResult r = vkCreateBufferView(ctx.device, &vi, nullptr, &b.view);
    if (r != VK_SUCCESS) {
        destroyBuffer(ctx, b);
        VK_CHECK(r);
    }
    return b;
}

void destroyBuffer(Context& ctx, Buffer& b) {
    if (b.view) vkDestroyBufferView(ctx.device, b.view, nullptr);
    if (b.buffer) vkDestroyBuffer(ctx.device, b.buffer, nullptr);
    freeDeviceMemory(ctx, b.memory, b.heap, b.allocSize);
    b = Buffer{};
}

void freeDeviceMemory(Context& ctx, VkDeviceMemory memory, uint32_t heap, VkDeviceSize size) {
    if (!memory) return;
    vkFreeMemory(ctx.device, memory, nullptr);
    std::lock_guard<std::mutex> lock(ctx.heapMutex);
    ctx.heapUsed[heap] -= std::min(ctx.heapUsed[heap], size);
}

static constexpr VkDeviceSize kStagingChunk = 64ull << 20;

void uploadToBuffer(Context& ctx, Buffer& dst, const void* data, size_t bytes, VkDeviceSize offset) {
    if (offset + bytes > dst.size) throw VulkanError("upload past the end of a buffer");
    if (dst.mapped) {
        std::memcpy(static_cast<char*>(dst.mapped) + offset, data, bytes);
        if (!dst.coherent) {
            VkMappedMemoryRange r{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
            r.memory = dst.memory;
            r.size = VK_WHOLE_SIZE;
            VK_CHECK(vkFlushMappedMemoryRanges(ctx.device, 1, &r));
        }
        return;
    }
    OwnedBuffer staging(ctx, createBuffer(ctx, std::min<VkDeviceSize>(bytes, kStagingChunk),
                                          VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::Upload));
    for (size_t done = 0; done < bytes;) {
        const size_t n = std::min<size_t>(bytes - done, kStagingChunk);
        std::memcpy(staging->mapped, static_cast<const char*>(data) + done, n);
        VkCommandBuffer cmd = beginOneShot(ctx);
        VkBufferCopy c{0, offset + done, n};
        vkCmdCopyBuffer(cmd, staging->buffer, dst.buffer, 1, &c);
        submitAndWait(ctx, cmd);
        done += n;
    }
}

void readbackFromBuffer(Context& ctx, const Buffer& src, void* data, size_t bytes, VkDeviceSize offset) {
    if (offset + bytes > src.size) throw VulkanError("readback past the end of a buffer");
    if (src.mapped) {
        if (!src.coherent) {
            VkMappedMemoryRange r{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
            r.memory = src.memory;
            r.size = VK_WHOLE_SIZE;
            VK_CHECK(vkInvalidateMappedMemoryRanges(ctx.device, 1, &r));
        }
        std::memcpy(data, static_cast<const char*>(src.mapped) + offset, bytes);
        return;
    }
    OwnedBuffer staging(ctx, createBuffer(ctx, std::min<VkDeviceSize>(bytes, kStagingChunk),
                                          VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Readback));
    for (size_t done = 0; done < bytes;) {
        const size_t n = std::min<size_t>(bytes - done, kStagingChunk);
        VkCommandBuffer cmd = beginOneShot(ctx);
        VkBufferCopy c{offset + done, 0, n};
        vkCmdCopyBuffer(cmd, src.buffer, staging->buffer, 1, &c);
        submitAndWait(ctx, cmd);
        if (!staging->coherent) {
            VkMappedMemoryRange r{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
            r.memory = staging->memory;
            r.size = VK_WHOLE_SIZE;
            VK_CHECK(vkInvalidateMappedMemoryRanges(ctx.device, 1, &r));
        }
        std::memcpy(static_cast<char*>(data) + done, staging->mapped, n);
        done += n;
    }
}

}  // namespace envlight::gpu
