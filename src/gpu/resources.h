// Buffers and their memory. Every allocation is checked against maxMemoryAllocationSize and
// against our own per-heap accounting, since lavapipe over-commits instead of failing.
#pragma once

#include <cstddef>

#include "gpu/device.h"

namespace envlight::gpu {

enum class MemoryUse {
    Device,    // device-local; host-visible too where the device is unified (lavapipe, iGPUs)
    Upload,    // host-visible, written by the host
    Readback,  // host-visible and cached where possible, read by the host
};

struct Buffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    VkDeviceAddress address = 0;  // when created with VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT
    void* mapped = nullptr;       // persistently mapped when host-visible
    bool coherent = false;
    uint32_t heap = 0;
    VkDeviceSize allocSize = 0;  // what heapUsed was charged
};

// Throws VulkanError (VK_ERROR_OUT_OF_DEVICE_MEMORY) if the allocation would exceed the heap
// budget (heapBudgetFraction of the heap size) or maxMemoryAllocationSize.
Buffer createBuffer(Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use);
void destroyBuffer(Context& ctx, Buffer& b);

// Bytes still available in the heap a Device buffer would come from, under our budget.
VkDeviceSize deviceBudgetLeft(const Context& ctx);
constexpr double kHeapBudgetFraction = 0.85;

// Host <-> buffer copies. Mapped buffers are copied directly; others go through a staging
// buffer in chunks.
void uploadToBuffer(Context& ctx, Buffer& dst, const void* data, size_t bytes, VkDeviceSize offset = 0);
void readbackFromBuffer(Context& ctx, const Buffer& src, void* data, size_t bytes, VkDeviceSize offset = 0);

// RAII owner for a Buffer (moves only).
class OwnedBuffer {
public:
    OwnedBuffer() = default;
    OwnedBuffer(Context& ctx, Buffer b) : ctx_(&ctx), b_(b) {}
    OwnedBuffer(OwnedBuffer&& o) noexcept : ctx_(o.ctx_), b_(o.b_) { o.b_ = Buffer{}; }
    OwnedBuffer& operator=(OwnedBuffer&& o) noexcept {
        if (this != &o) {
            reset();
            ctx_ = o.ctx_;
            b_ = o.b_;
            o.b_ = Buffer{};
        }
        return *this;
    }
    ~OwnedBuffer() { reset(); }
    void reset() {
        if (ctx_ && b_.buffer) destroyBuffer(*ctx_, b_);
        b_ = Buffer{};
    }
    Buffer& get() { return b_; }
    const Buffer& get() const { return b_; }
    Buffer* operator->() { return &b_; }
    const Buffer* operator->() const { return &b_; }

private:
    Context* ctx_ = nullptr;
    Buffer b_;
};

}  // namespace envlight::gpu
