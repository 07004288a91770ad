// Buffers and their memory. Every allocation is checked against maxMemoryAllocationSize and
// against our own per-heap accounting, since lavapipe over-commits instead of failing.
#pragma once

#include <cstddef>

#include "gpu/vk/device.h"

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
    VkBufferView view = VK_NULL_HANDLE;  // createTexelBuffer's view of all of it
};

// Throws VulkanError (VK_ERROR_OUT_OF_DEVICE_MEMORY) if the allocation would exceed the heap
// budget (heapBudgetFraction of the heap size) or maxMemoryAllocationSize.
Buffer createBuffer(Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use);
void destroyBuffer(Context& ctx, Buffer& b);
// Frees `memory` (if any) and gives its `size` back to heap `heap`'s budget: buffers' and
// images' memory alike.
void freeDeviceMemory(Context& ctx, VkDeviceMemory memory, uint32_t heap, VkDeviceSize size);

// A buffer that shaders read as one uniform texel buffer of `format` (32-bit unsigned, 1 or 4
// channels: texelBytes):
// createBuffer with VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT added, and Buffer::view over all of
// it (destroyBuffer frees both). Why: Mesa 22.3's llvmpipe loads a storage buffer at an index
// it cannot prove uniform with a loop over the vector's lanes that inserts each lane's value
// through the stack (a failed store-to-load forward per lane and component), where a texel
// fetch gathers; see shaders/shade.frag. Throws VulkanError past maxTexelBufferElements.
Buffer createTexelBuffer(Context& ctx, VkDeviceSize size, VkFormat format, VkBufferUsageFlags usage, MemoryUse use);
uint32_t texelBytes(VkFormat format);

// Bytes still available in the heap a Device buffer would come from, under our budget.
VkDeviceSize deviceBudgetLeft(const Context& ctx);
constexpr double kHeapBudgetFraction = 0.85;

// Host <-> buffer copies. Mapped buffers are copied directly; others go through a staging
// buffer in chunks.
void uploadToBuffer(Context& ctx, Buffer& dst, const void* data, size_t bytes, VkDeviceSize offset = 0);
void readbackFromBuffer(Context& ctx, const Buffer& src, void* data, size_t bytes, VkDeviceSize offset = 0);

// RAII owner of a T made on a Context (moves only): Destroy frees it; T::*Handle is its Vulkan
// handle, null when empty. OwnedBuffer here, OwnedImage in images.h.
template <class T, void (*Destroy)(Context&, T&), auto Handle>
class Owned {
public:
    Owned() = default;
    Owned(Context& ctx, T value) : ctx_(&ctx), v_(value) {}
    Owned(Owned&& o) noexcept : ctx_(o.ctx_), v_(o.v_) { o.v_ = T{}; }
    Owned& operator=(Owned&& o) noexcept {
        if (this != &o) {
            reset();
            ctx_ = o.ctx_;
            v_ = o.v_;
            o.v_ = T{};
        }
        return *this;
    }
    ~Owned() { reset(); }
    void reset() {
        if (ctx_ && v_.*Handle) Destroy(*ctx_, v_);
        v_ = T{};
    }
    explicit operator bool() const { return v_.*Handle != VK_NULL_HANDLE; }
    T& get() { return v_; }
    const T& get() const { return v_; }
    T* operator->() { return &v_; }
    const T* operator->() const { return &v_; }

private:
    Context* ctx_ = nullptr;
    T v_;
};

using OwnedBuffer = Owned<Buffer, destroyBuffer, &Buffer::buffer>;

}  // namespace envlight::gpu
