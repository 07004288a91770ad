#include "gpu/vk/device.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "gpu/vk/vk_check.h"

namespace envlight::gpu {

const char* DeviceInfo::typeName() const {
    switch (type) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
        case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
        default: return "other";
    }
}

static VKAPI_ATTR VkBool32 VKAPI_CALL debugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                    VkDebugUtilsMessageTypeFlagsEXT type,
                                                    const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                    void* user) {
    auto* ctx = static_cast<Context*>(user);
    const bool error = severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    const bool warning = severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT;
    // Only validation and performance messages count; general (loader) chatter does not.
    const bool counts = type & (VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT);
    if (!(error || warning) || !counts) return VK_FALSE;
    (error ? ctx->validationErrors : ctx->validationWarnings)++;
    const std::string msg = std::string(error ? "validation error: " : "validation warning: ") +
                            (data && data->pMessage ? data->pMessage : "");
    {
        std::lock_guard<std::mutex> lock(ctx->messageMutex);
        if (ctx->validationMessages.size() < 100) ctx->validationMessages.push_back(msg);
    }
    if (!ctx->quiet) std::fprintf(stderr, "envlight: %s\n", msg.c_str());
    return VK_FALSE;
}

static bool hasLayer(const char* name) {
    uint32_t n = 0;
    VK_CHECK(vkEnumerateInstanceLayerProperties(&n, nullptr));
    std::vector<VkLayerProperties> layers(n);
    VK_CHECK(vkEnumerateInstanceLayerProperties(&n, layers.data()));
    for (auto& l : layers)
        if (!std::strcmp(l.layerName, name)) return true;
    return false;
}

static bool hasInstanceExtension(const char* name) {
    uint32_t n = 0;
    VK_CHECK(vkEnumerateInstanceExtensionProperties(nullptr, &n, nullptr));
    std::vector<VkExtensionProperties> exts(n);
    VK_CHECK(vkEnumerateInstanceExtensionProperties(nullptr, &n, exts.data()));
    for (auto& e : exts)
        if (!std::strcmp(e.extensionName, name)) return true;
    return false;
}

static VkInstance createInstance(const ContextOptions& opt, bool validation, bool debugUtils) {
    loadVulkanLoader();
    uint32_t version = VK_API_VERSION_1_0;
    if (vkEnumerateInstanceVersion) vkEnumerateInstanceVersion(&version);
    if (version < VK_API_VERSION_1_2)
        throw VulkanUnavailable("Vulkan 1.2 is required; the loader offers " +
                                std::to_string(VK_API_VERSION_MAJOR(version)) + "." +
                                std::to_string(VK_API_VERSION_MINOR(version)));
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "envlight";
    app.pEngineName = "envlight";
    app.apiVersion = VK_API_VERSION_1_2;
    std::vector<const char*> exts;
    for (auto& e : opt.instanceExtensions) exts.push_back(e.c_str());
    if (debugUtils) exts.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    const char* layer = "VK_LAYER_KHRONOS_validation";
    VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ci.pApplicationInfo = &app;
    ci.enabledExtensionCount = uint32_t(exts.size());
    ci.ppEnabledExtensionNames = exts.data();
    ci.enabledLayerCount = validation ? 1 : 0;
    ci.ppEnabledLayerNames = &layer;
    VkInstance instance = VK_NULL_HANDLE;
    const VkResult r = vkCreateInstance(&ci, nullptr, &instance);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
        throw VulkanUnavailable("no Vulkan driver: vkCreateInstance found no ICD (install mesa-vulkan-drivers)");
    VK_CHECK(r);
    return instance;
}

static int typeRank(VkPhysicalDeviceType t) {
    switch (t) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
        case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
        default: return 4;
    }
}

static std::vector<VkPhysicalDevice> physicalDevices(VkInstance instance) {
    uint32_t n = 0;
    VK_CHECK(vkEnumeratePhysicalDevices(instance, &n, nullptr));
    std::vector<VkPhysicalDevice> devs(n);
    if (n) VK_CHECK(vkEnumeratePhysicalDevices(instance, &n, devs.data()));
    return devs;
}

static DeviceInfo describe(VkPhysicalDevice d, int index) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(d, &p);
    return DeviceInfo{index, p.deviceName, p.deviceType, p.apiVersion};
}

std::vector<DeviceInfo> listDevices() {
    ContextOptions opt;
    VkInstance instance = createInstance(opt, false, false);
    loadInstanceFunctions(instance);
    std::vector<DeviceInfo> out;
    int i = 0;
    for (auto d : physicalDevices(instance)) out.push_back(describe(d, i++));
    vkDestroyInstance(instance, nullptr);
    return out;
}

static bool deviceHasExtension(VkPhysicalDevice d, const char* name) {
    uint32_t n = 0;
    vkEnumerateDeviceExtensionProperties(d, nullptr, &n, nullptr);
    std::vector<VkExtensionProperties> exts(n);
    vkEnumerateDeviceExtensionProperties(d, nullptr, &n, exts.data());
    for (auto& e : exts)
        if (!std::strcmp(e.extensionName, name)) return true;
    return false;
}

static int findQueueFamily(VkPhysicalDevice d, bool graphics) {
    uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d, &n, nullptr);
    std::vector<VkQueueFamilyProperties> fams(n);
    vkGetPhysicalDeviceQueueFamilyProperties(d, &n, fams.data());
    for (uint32_t i = 0; i < n; ++i) {
        const VkQueueFlags need = VK_QUEUE_COMPUTE_BIT | (graphics ? VK_QUEUE_GRAPHICS_BIT : 0);
        if ((fams[i].queueFlags & need) == need) return int(i);
    }
    return -1;
}

static void createLogicalDevice(Context& ctx, const ContextOptions& options);

std::unique_ptr<Context> createContext(const ContextOptions& options) {
    auto ctx = std::make_unique<Context>();
    const char* envValidation = std::getenv("ENVLIGHT_VALIDATION");
    const bool validation = options.validation || (envValidation && std::strcmp(envValidation, "0") != 0);
    ctx->quiet = options.quiet;
    loadVulkanLoader();
    if (validation && !hasLayer("VK_LAYER_KHRONOS_validation"))
        throw VulkanUnavailable("validation requested but VK_LAYER_KHRONOS_validation is not installed "
                                "(install vulkan-validationlayers)");
    const bool debugUtils = validation && hasInstanceExtension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    if (validation && !debugUtils)
        throw VulkanUnavailable("validation requested but VK_EXT_debug_utils is unavailable");
    ctx->instance = createInstance(options, validation, debugUtils);
    loadInstanceFunctions(ctx->instance);
    ctx->validation = validation;

    if (validation) {
        // A real messenger, registered on the instance: it sees every message after creation,
        // unlike one that is only chained into VkInstanceCreateInfo.
        VkDebugUtilsMessengerCreateInfoEXT mi{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
        mi.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
        mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                         VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
        mi.pfnUserCallback = debugCallback;
        mi.pUserData = ctx.get();
        VK_CHECK(vkCreateDebugUtilsMessengerEXT(ctx->instance, &mi, nullptr, &ctx->messenger));
    }

    const auto devs = physicalDevices(ctx->instance);
    if (devs.empty()) throw VulkanUnavailable("no Vulkan device: the driver reports no physical devices");
    int chosen = options.deviceIndex;
    if (chosen < 0) {
        if (const char* e = std::getenv("ENVLIGHT_DEVICE"); e && *e) {
            char* end = nullptr;
            const long v = std::strtol(e, &end, 10);
            if (*end || v < 0) throw VulkanUnavailable(std::string("ENVLIGHT_DEVICE=") + e + " is not a device index");
            chosen = int(v);
        }
    }
    if (chosen >= int(devs.size()))
        throw VulkanUnavailable("device " + std::to_string(chosen) + " does not exist (" +
                                std::to_string(devs.size()) + " Vulkan device(s); see `envlight devices`)");
    if (chosen < 0) {
        int bestRank = 1 << 30;
        for (size_t i = 0; i < devs.size(); ++i) {
            const DeviceInfo di = describe(devs[i], int(i));
            if (di.apiVersion < VK_API_VERSION_1_2 || findQueueFamily(devs[i], options.needGraphics) < 0) continue;
            if (typeRank(di.type) < bestRank) bestRank = typeRank(di.type), chosen = int(i);
        }
        if (chosen < 0) throw VulkanUnavailable("no Vulkan 1.2 device with a compute queue");
    }
    ctx->physical = devs[chosen];
    ctx->info = describe(ctx->physical, chosen);
    createLogicalDevice(*ctx, options);
    return ctx;
}

std::unique_ptr<Context> createDeviceContext(const Context& parent, const ContextOptions& options) {
    auto ctx = std::make_unique<Context>();
    ctx->instance = parent.instance;
    ctx->ownsInstance = false;
    ctx->physical = parent.physical;
    ctx->info = parent.info;
    ctx->validation = parent.validation;
    ctx->quiet = parent.quiet;
    createLogicalDevice(*ctx, options);
    return ctx;
}

// The logical device, its queue and command pool on ctx.physical, and what the kernels need to
// know of the device.
static void createLogicalDevice(Context& c, const ContextOptions& options) {
    Context* ctx = &c;
    if (ctx->info.apiVersion < VK_API_VERSION_1_2)
        throw VulkanUnavailable("device " + ctx->info.name + " supports only Vulkan " +
                                std::to_string(VK_API_VERSION_MAJOR(ctx->info.apiVersion)) + "." +
                                std::to_string(VK_API_VERSION_MINOR(ctx->info.apiVersion)) + "; 1.2 is required");
    const int qf = findQueueFamily(ctx->physical, options.needGraphics);
    if (qf < 0) throw VulkanUnavailable("device " + ctx->info.name + " has no suitable queue family");
    ctx->queueFamily = uint32_t(qf);

    vkGetPhysicalDeviceProperties(ctx->physical, &ctx->props);
    vkGetPhysicalDeviceMemoryProperties(ctx->physical, &ctx->memory);
    ctx->heapUsed.assign(ctx->memory.memoryHeapCount, 0);
    VkPhysicalDeviceSubgroupProperties sub{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
    VkPhysicalDeviceMaintenance3Properties m3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
    sub.pNext = &m3;
    VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    p2.pNext = &sub;
    vkGetPhysicalDeviceProperties2(ctx->physical, &p2);
    ctx->subgroupSize = (sub.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) ? sub.subgroupSize : 0;
    ctx->subgroupOps = sub.supportedOperations;
    ctx->maxAllocation = m3.maxMemoryAllocationSize;

    // Features: float64 and buffer device addresses for the SAT kernels, when present.
    VkPhysicalDeviceVulkan12Features have12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    VkPhysicalDeviceSubgroupSizeControlFeaturesEXT haveSsc{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_SIZE_CONTROL_FEATURES_EXT};
    const bool sscExt = deviceHasExtension(ctx->physical, VK_EXT_SUBGROUP_SIZE_CONTROL_EXTENSION_NAME);
    if (sscExt) have12.pNext = &haveSsc;
    VkPhysicalDeviceFeatures2 haveF{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    haveF.pNext = &have12;
    vkGetPhysicalDeviceFeatures2(ctx->physical, &haveF);

    VkPhysicalDeviceFeatures2 f{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    f.features.shaderFloat64 = haveF.features.shaderFloat64;
    f.features.shaderInt64 = haveF.features.shaderInt64;
    f.features.samplerAnisotropy = haveF.features.samplerAnisotropy;
    f.features.depthClamp = haveF.features.depthClamp;
    f.features.depthBiasClamp = haveF.features.depthBiasClamp;
    f.features.fillModeNonSolid = haveF.features.fillModeNonSolid;
    VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    f12.bufferDeviceAddress = have12.bufferDeviceAddress;
    f12.hostQueryReset = have12.hostQueryReset;
    f12.scalarBlockLayout = have12.scalarBlockLayout;
    f.pNext = &f12;
    VkPhysicalDeviceSubgroupSizeControlFeaturesEXT ssc{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_SIZE_CONTROL_FEATURES_EXT};
    std::vector<const char*> exts;
    if (sscExt && haveSsc.computeFullSubgroups) {
        ssc.computeFullSubgroups = VK_TRUE;
        f12.pNext = &ssc;
        exts.push_back(VK_EXT_SUBGROUP_SIZE_CONTROL_EXTENSION_NAME);
        ctx->subgroupSizeControl = true;
    }
    if (options.needSwapchain) exts.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
    ctx->float64 = f.features.shaderFloat64 && f.features.shaderInt64 && f12.bufferDeviceAddress;

    float priority = 1.0f;
    VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qci.queueFamilyIndex = ctx->queueFamily;
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;
    VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    dci.pNext = &f;
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    dci.enabledExtensionCount = uint32_t(exts.size());
    dci.ppEnabledExtensionNames = exts.data();
    VK_CHECK(vkCreateDevice(ctx->physical, &dci, nullptr, &ctx->device));
    loadDeviceFunctions(ctx->instance);
    vkGetDeviceQueue(ctx->device, ctx->queueFamily, 0, &ctx->queue);

    uint32_t nq = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(ctx->physical, &nq, nullptr);
    std::vector<VkQueueFamilyProperties> fams(nq);
    vkGetPhysicalDeviceQueueFamilyProperties(ctx->physical, &nq, fams.data());
    ctx->timestamps = fams[ctx->queueFamily].timestampValidBits > 0 && ctx->props.limits.timestampPeriod > 0;

    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = ctx->queueFamily;
    VK_CHECK(vkCreateCommandPool(ctx->device, &pci, nullptr, &ctx->commandPool));
}

Context::~Context() {
    if (device) {
        vkDeviceWaitIdle(device);
        if (commandPool) vkDestroyCommandPool(device, commandPool, nullptr);
        vkDestroyDevice(device, nullptr);
    }
    if (!ownsInstance) return;
    if (messenger) vkDestroyDebugUtilsMessengerEXT(instance, messenger, nullptr);
    if (instance) vkDestroyInstance(instance, nullptr);
}

VkCommandBuffer beginOneShot(Context& ctx) {
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = ctx.commandPool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VkCommandBuffer cmd;
    VK_CHECK(vkAllocateCommandBuffers(ctx.device, &ai, &cmd));
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
    return cmd;
}

void submitAndWait(Context& ctx, VkCommandBuffer cmd) {
    VK_CHECK(vkEndCommandBuffer(cmd));
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence fence;
    VK_CHECK(vkCreateFence(ctx.device, &fci, nullptr, &fence));
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    VkResult r = vkQueueSubmit(ctx.queue, 1, &si, fence);
    if (r == VK_SUCCESS) r = vkWaitForFences(ctx.device, 1, &fence, VK_TRUE, UINT64_MAX);
    vkDestroyFence(ctx.device, fence, nullptr);
    vkFreeCommandBuffers(ctx.device, ctx.commandPool, 1, &cmd);
    VK_CHECK(r);
}

void computeBarrier(VkCommandBuffer cmd) {
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                       VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_HOST_BIT,
                         0, 1, &mb, 0, nullptr, 0, nullptr);
}

}  // namespace envlight::gpu
