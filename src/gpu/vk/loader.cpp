#include "gpu/vk/loader.h"

#include <dlfcn.h>

#include <cstdlib>
#include <string>

#include "gpu/vk/vk_check.h"

#define ENVLIGHT_VK_DEFINE(name) PFN_##name name = nullptr;
ENVLIGHT_VK_GLOBAL_FUNCS(ENVLIGHT_VK_DEFINE)
ENVLIGHT_VK_INSTANCE_FUNCS(ENVLIGHT_VK_DEFINE)
ENVLIGHT_VK_DEVICE_FUNCS(ENVLIGHT_VK_DEFINE)
PFN_vkGetInstanceProcAddr vkGetInstanceProcAddr = nullptr;
#undef ENVLIGHT_VK_DEFINE

namespace envlight::gpu {

void loadVulkanLoader() {
    if (vkGetInstanceProcAddr) return;
    const char* name = std::getenv("ENVLIGHT_VULKAN_LOADER");
    if (!name || !*name) name = "libvulkan.so.1";
    void* lib = dlopen(name, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        throw VulkanUnavailable(std::string("no Vulkan loader: cannot open ") + name +
                                " (install libvulkan1 and a driver such as mesa-vulkan-drivers)");
    }
    vkGetInstanceProcAddr = reinterpret_cast<PFN_vkGetInstanceProcAddr>(dlsym(lib, "vkGetInstanceProcAddr"));
    if (!vkGetInstanceProcAddr)
        throw VulkanUnavailable(std::string("no Vulkan loader: ") + name + " has no vkGetInstanceProcAddr");
#define ENVLIGHT_VK_LOAD(fn) fn = reinterpret_cast<PFN_##fn>(vkGetInstanceProcAddr(nullptr, #fn));
    ENVLIGHT_VK_GLOBAL_FUNCS(ENVLIGHT_VK_LOAD)
#undef ENVLIGHT_VK_LOAD
    if (!vkCreateInstance) throw VulkanUnavailable("no Vulkan loader: vkCreateInstance missing");
}

void loadInstanceFunctions(VkInstance instance) {
#define ENVLIGHT_VK_LOAD(fn) fn = reinterpret_cast<PFN_##fn>(vkGetInstanceProcAddr(instance, #fn));
    ENVLIGHT_VK_INSTANCE_FUNCS(ENVLIGHT_VK_LOAD)
#undef ENVLIGHT_VK_LOAD
}

void loadDeviceFunctions(VkInstance instance) {
#define ENVLIGHT_VK_LOAD(fn) fn = reinterpret_cast<PFN_##fn>(vkGetInstanceProcAddr(instance, #fn));
    ENVLIGHT_VK_DEVICE_FUNCS(ENVLIGHT_VK_LOAD)
#undef ENVLIGHT_VK_LOAD
}

}  // namespace envlight::gpu
