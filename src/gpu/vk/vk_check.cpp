#include "gpu/vk/vk_check.h"

#include <filesystem>

namespace envlight::gpu {

const char* resultName(VkResult r) {
    switch (r) {
#define CASE(x) \
    case x:     \
        return #x;
        CASE(VK_SUCCESS)
        CASE(VK_NOT_READY)
        CASE(VK_TIMEOUT)
        CASE(VK_INCOMPLETE)
        CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
        CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        CASE(VK_ERROR_INITIALIZATION_FAILED)
        CASE(VK_ERROR_DEVICE_LOST)
        CASE(VK_ERROR_MEMORY_MAP_FAILED)
        CASE(VK_ERROR_LAYER_NOT_PRESENT)
        CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
        CASE(VK_ERROR_FEATURE_NOT_PRESENT)
        CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
        CASE(VK_ERROR_TOO_MANY_OBJECTS)
        CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
        CASE(VK_ERROR_FRAGMENTED_POOL)
        CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
        CASE(VK_ERROR_SURFACE_LOST_KHR)
        CASE(VK_ERROR_OUT_OF_DATE_KHR)
        CASE(VK_SUBOPTIMAL_KHR)
        CASE(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
#undef CASE
        default:
            return "VK_ERROR_UNKNOWN";
    }
}

void throwVkError(VkResult r, const char* expr, const char* file, int line) {
    const std::string where = std::filesystem::path(file).filename().string() + ":" + std::to_string(line);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED)
        throw VulkanUnavailable(std::string("Vulkan unavailable: ") + expr + " returned " + resultName(r) + " (" +
                                where + ")");
    throw VulkanError(std::string(expr) + " failed with " + resultName(r) + " (" + where + ")", r);
}

}  // namespace envlight::gpu
