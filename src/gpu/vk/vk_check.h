// Vulkan error handling. VK_CHECK is active in every build type: a failed call throws
// VulkanError naming the call, the result and the source line.
#pragma once

#include <vulkan/vulkan.h>

#include <stdexcept>
#include <string>

namespace envlight::gpu {

// No usable Vulkan at all: no loader, no driver (ICD), or no suitable device. Exit code 3.
struct VulkanUnavailable : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// A Vulkan call failed, or a device limit would be exceeded. Exit code 4.
struct VulkanError : std::runtime_error {
    VulkanError(const std::string& what, VkResult r = VK_ERROR_UNKNOWN) : std::runtime_error(what), result(r) {}
    VkResult result;
};

const char* resultName(VkResult r);
[[noreturn]] void throwVkError(VkResult r, const char* expr, const char* file, int line);

}  // namespace envlight::gpu

#define VK_CHECK(expr)                                                                          \
    do {                                                                                        \
        const VkResult vk_check_result_ = (expr);                                               \
        if (vk_check_result_ != VK_SUCCESS)                                                     \
            ::envlight::gpu::throwVkError(vk_check_result_, #expr, __FILE__, __LINE__);         \
    } while (0)
