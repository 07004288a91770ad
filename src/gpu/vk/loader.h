// Run-time Vulkan loader: libvulkan.so.1 is opened with dlopen, so a machine without any
// Vulkan loader gets a one-line error (VulkanUnavailable) instead of a dynamic-linker failure.
// The functions live in global pointers named like the prototypes (VK_NO_PROTOTYPES is set),
// volk-style: one instance per process at a time. Device functions come from
// vkGetInstanceProcAddr, so they serve every device of that instance (the viewer has two).
#pragma once

#include <vulkan/vulkan.h>

#define ENVLIGHT_VK_GLOBAL_FUNCS(X) \
    X(vkCreateInstance)             \
    X(vkEnumerateInstanceVersion)   \
    X(vkEnumerateInstanceLayerProperties) \
    X(vkEnumerateInstanceExtensionProperties)

#define ENVLIGHT_VK_INSTANCE_FUNCS(X)               \
    X(vkDestroyInstance)                            \
    X(vkEnumeratePhysicalDevices)                   \
    X(vkGetPhysicalDeviceProperties)                \
    X(vkGetPhysicalDeviceProperties2)               \
    X(vkGetPhysicalDeviceFeatures)                  \
    X(vkGetPhysicalDeviceFeatures2)                 \
    X(vkGetPhysicalDeviceQueueFamilyProperties)     \
    X(vkGetPhysicalDeviceMemoryProperties)          \
    X(vkGetPhysicalDeviceFormatProperties)          \
    X(vkEnumerateDeviceExtensionProperties)         \
    X(vkCreateDevice)                               \
    X(vkGetDeviceProcAddr)                          \
    X(vkCreateDebugUtilsMessengerEXT)               \
    X(vkDestroyDebugUtilsMessengerEXT)              \
    X(vkDestroySurfaceKHR)                          \
    X(vkGetPhysicalDeviceSurfaceSupportKHR)         \
    X(vkGetPhysicalDeviceSurfaceCapabilitiesKHR)    \
    X(vkGetPhysicalDeviceSurfaceFormatsKHR)         \
    X(vkGetPhysicalDeviceSurfacePresentModesKHR)

#define ENVLIGHT_VK_DEVICE_FUNCS(X)         \
    X(vkDestroyDevice)                      \
    X(vkGetDeviceQueue)                     \
    X(vkDeviceWaitIdle)                     \
    X(vkQueueSubmit)                        \
    X(vkQueueWaitIdle)                      \
    X(vkCreateBuffer)                       \
    X(vkDestroyBuffer)                      \
    X(vkCreateBufferView)                   \
    X(vkDestroyBufferView)                  \
    X(vkGetBufferMemoryRequirements)        \
    X(vkGetBufferDeviceAddress)             \
    X(vkAllocateMemory)                     \
    X(vkFreeMemory)                         \
    X(vkBindBufferMemory)                   \
    X(vkMapMemory)                          \
    X(vkUnmapMemory)                        \
    X(vkFlushMappedMemoryRanges)            \
    X(vkInvalidateMappedMemoryRanges)       \
    X(vkCreateImage)                        \
    X(vkDestroyImage)                       \
    X(vkGetImageMemoryRequirements)         \
    X(vkBindImageMemory)                    \
    X(vkCreateImageView)                    \
    X(vkDestroyImageView)                   \
    X(vkCreateSampler)                      \
    X(vkDestroySampler)                     \
    X(vkCreateShaderModule)                 \
    X(vkDestroyShaderModule)                \
    X(vkCreatePipelineLayout)               \
    X(vkDestroyPipelineLayout)              \
    X(vkCreateComputePipelines)             \
    X(vkCreateGraphicsPipelines)            \
    X(vkDestroyPipeline)                    \
    X(vkCreateDescriptorSetLayout)          \
    X(vkDestroyDescriptorSetLayout)         \
    X(vkCreateDescriptorPool)               \
    X(vkDestroyDescriptorPool)              \
    X(vkResetDescriptorPool)                \
    X(vkAllocateDescriptorSets)             \
    X(vkUpdateDescriptorSets)               \
    X(vkCreateRenderPass)                   \
    X(vkDestroyRenderPass)                  \
    X(vkCreateFramebuffer)                  \
    X(vkDestroyFramebuffer)                 \
    X(vkCreateCommandPool)                  \
    X(vkDestroyCommandPool)                 \
    X(vkResetCommandPool)                   \
    X(vkAllocateCommandBuffers)             \
    X(vkFreeCommandBuffers)                 \
    X(vkBeginCommandBuffer)                 \
    X(vkEndCommandBuffer)                   \
    X(vkCmdBindPipeline)                    \
    X(vkCmdBindDescriptorSets)              \
    X(vkCmdPushConstants)                   \
    X(vkCmdDispatch)                        \
    X(vkCmdPipelineBarrier)                 \
    X(vkCmdCopyBuffer)                      \
    X(vkCmdFillBuffer)                      \
    X(vkCmdCopyBufferToImage)               \
    X(vkCmdCopyImageToBuffer)               \
    X(vkCmdBlitImage)                       \
    X(vkCmdCopyImage)                       \
    X(vkCmdBeginRenderPass)                 \
    X(vkCmdEndRenderPass)                   \
    X(vkCmdBindVertexBuffers)               \
    X(vkCmdBindIndexBuffer)                 \
    X(vkCmdDraw)                            \
    X(vkCmdDrawIndexed)                     \
    X(vkCmdSetViewport)                     \
    X(vkCmdSetScissor)                      \
    X(vkCmdSetDepthBias)                    \
    X(vkCmdWriteTimestamp)                  \
    X(vkCmdResetQueryPool)                  \
    X(vkCreateQueryPool)                    \
    X(vkDestroyQueryPool)                   \
    X(vkGetQueryPoolResults)                \
    X(vkCreateFence)                        \
    X(vkDestroyFence)                       \
    X(vkWaitForFences)                      \
    X(vkResetFences)                        \
    X(vkCreateSemaphore)                    \
    X(vkDestroySemaphore)                   \
    X(vkCreateSwapchainKHR)                 \
    X(vkDestroySwapchainKHR)                \
    X(vkGetSwapchainImagesKHR)              \
    X(vkAcquireNextImageKHR)                \
    X(vkQueuePresentKHR)

#define ENVLIGHT_VK_DECLARE(name) extern PFN_##name name;
ENVLIGHT_VK_GLOBAL_FUNCS(ENVLIGHT_VK_DECLARE)
ENVLIGHT_VK_INSTANCE_FUNCS(ENVLIGHT_VK_DECLARE)
ENVLIGHT_VK_DEVICE_FUNCS(ENVLIGHT_VK_DECLARE)
extern PFN_vkGetInstanceProcAddr vkGetInstanceProcAddr;
#undef ENVLIGHT_VK_DECLARE

namespace envlight::gpu {

// Opens the loader (once). Throws VulkanUnavailable naming the cause. ENVLIGHT_VULKAN_LOADER
// overrides the library name (tests use it to simulate a machine without Vulkan).
void loadVulkanLoader();
void loadInstanceFunctions(VkInstance instance);
void loadDeviceFunctions(VkInstance instance);

}  // namespace envlight::gpu
