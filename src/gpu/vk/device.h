// Instance, debug messenger, physical-device choice and logical device. Accepts CPU devices
// (lavapipe reports VK_PHYSICAL_DEVICE_TYPE_CPU) and prefers discrete > integrated > virtual >
// CPU. Works headless: no window-system extension is required.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "gpu/vk/loader.h"

namespace envlight::gpu {

struct ContextOptions {
    // Enable VK_LAYER_KHRONOS_validation and a real debug messenger. Also forced on by the
    // environment variable ENVLIGHT_VALIDATION=1 (the test suite sets it). When requested and
    // the layer is missing, context creation fails: tests must never run unvalidated.
    bool validation = false;
    // Physical device index as listed by `envlight devices`; -1 = automatic. The environment
    // variable ENVLIGHT_DEVICE overrides an automatic choice.
    int deviceIndex = -1;
    // Extra instance extensions (a window front end passes GLFW's).
    std::vector<std::string> instanceExtensions;
    bool needGraphics = false;  // queue family must also support graphics
    bool needSwapchain = false;
    bool quiet = false;          // do not print validation messages to stderr (they are still counted)
};

struct DeviceInfo {
    int index = 0;
    std::string name;
    VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
    uint32_t apiVersion = 0;
    const char* typeName() const;
};

struct Context {
    VkInstance instance = VK_NULL_HANDLE;
    bool ownsInstance = true;  // false for createDeviceContext's: the parent's instance and messenger
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
    VkPhysicalDevice physical = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    VkQueue queue = VK_NULL_HANDLE;
    uint32_t queueFamily = 0;
    VkCommandPool commandPool = VK_NULL_HANDLE;

    DeviceInfo info;
    VkPhysicalDeviceProperties props{};
    VkPhysicalDeviceMemoryProperties memory{};
    uint32_t subgroupSize = 0;
    VkSubgroupFeatureFlags subgroupOps = 0;
    bool float64 = false;
    bool subgroupSizeControl = false;  // VK_EXT_subgroup_size_control / 1.3: full subgroups can be required
    bool timestamps = false;
    VkDeviceSize maxAllocation = 0;  // maxMemoryAllocationSize

    // Bytes we have allocated per heap, checked against the heap size ourselves, because lavapipe
    // happily over-commits its 2 GiB heap instead of returning VK_ERROR_OUT_OF_DEVICE_MEMORY.
    // Guarded by heapMutex: a context used by one thread may see its resources freed on another
    // (the viewer's worker builds light tables that the main thread may release).
    std::vector<VkDeviceSize> heapUsed;
    mutable std::mutex heapMutex;

    bool validation = false;
    std::atomic<int> validationErrors{0};
    std::atomic<int> validationWarnings{0};
    std::mutex messageMutex;
    std::vector<std::string> validationMessages;
    bool quiet = false;

    Context() = default;
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;
    ~Context();
};

// Throws VulkanUnavailable (no loader / no driver / no device) or VulkanError.
std::unique_ptr<Context> createContext(const ContextOptions& options = {});
// A second logical device (own queue, command pool and heap accounting) on parent's instance and
// physical device, for work on another thread: Vulkan queues and command pools need external
// synchronisation, separate devices need none. Validation messages go to the parent's
// messenger and counts. options.needGraphics / needSwapchain apply; the instance options are
// the parent's. Must be destroyed before the parent.
std::unique_ptr<Context> createDeviceContext(const Context& parent, const ContextOptions& options = {});
std::vector<DeviceInfo> listDevices();

// Allocates, records, submits and waits: for one-off uploads and test dispatches.
VkCommandBuffer beginOneShot(Context& ctx);
void submitAndWait(Context& ctx, VkCommandBuffer cmd);

// A full compute->compute/transfer/host memory barrier (the kernels are a chain).
void computeBarrier(VkCommandBuffer cmd);

}  // namespace envlight::gpu
