#include "app/view/display.h"

#include <cstring>

#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include "gpu/vk/pipelines.h"
#include "gpu/vk/vk_check.h"

namespace envlight::view {

namespace {

void checkImGuiVk(VkResult r) {
    if (r != VK_SUCCESS) gpu::throwVkError(r, "a call of the Dear ImGui Vulkan backend", __FILE__, __LINE__);
}

PFN_vkVoidFunction loadForImGui(const char* name, void* instance) {
    return vkGetInstanceProcAddr(static_cast<VkInstance>(instance), name);
}

}  // namespace

Display::Display(gpu::Context& ctx, Window& window) : ctx_(ctx), window_(window) {
    swapchain_ = std::make_unique<gpu::Swapchain>(ctx, window.createSurface(ctx.instance), VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
    createRenderPass();
    swapchain_->setRenderPass(pass_);
    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = ctx.queueFamily;
    VK_CHECK(vkCreateCommandPool(ctx.device, &pci, nullptr, &pool_));
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VK_CHECK(vkAllocateCommandBuffers(ctx.device, &ai, &cmd_));
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    fci.flags = VK_FENCE_CREATE_SIGNALED_BIT;  // "the previous frame" is done before the first
    VK_CHECK(vkCreateFence(ctx.device, &fci, nullptr, &fence_));
    VkSemaphoreCreateInfo sci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VK_CHECK(vkCreateSemaphore(ctx.device, &sci, nullptr, &acquired_));
    quads_ = std::make_unique<QuadRenderer>(ctx, pass_);
    initImGui();
}

Display::~Display() {
    vkDeviceWaitIdle(ctx_.device);
    if (imguiVulkan_) ImGui_ImplVulkan_Shutdown();
    if (imguiGlfw_) ImGui_ImplGlfw_Shutdown();
    if (ImGui::GetCurrentContext()) ImGui::DestroyContext();
    quads_.reset();
    readback_.reset();
    if (imguiPool_) vkDestroyDescriptorPool(ctx_.device, imguiPool_, nullptr);
    vkDestroySemaphore(ctx_.device, acquired_, nullptr);
    vkDestroyFence(ctx_.device, fence_, nullptr);
    vkDestroyCommandPool(ctx_.device, pool_, nullptr);
    swapchain_.reset();  // before the render pass its framebuffers use
    vkDestroyRenderPass(ctx_.device, pass_, nullptr);
}

void Display::createRenderPass() {
    gpu::RenderPassDesc d;
    // The scene quad covers the image, or nothing does yet: cleared, then presented.
    d.attachments = {gpu::attachmentDescription(swapchain_->format(), VK_SAMPLE_COUNT_1_BIT, VK_ATTACHMENT_LOAD_OP_CLEAR,
                                                VK_ATTACHMENT_STORE_OP_STORE, VK_IMAGE_LAYOUT_UNDEFINED,
                                                VK_IMAGE_LAYOUT_PRESENT_SRC_KHR)};
    d.color = {{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL}};
    d.dependencies = {
        // The acquire semaphore is waited on at COLOR_ATTACHMENT_OUTPUT: the layout transition and
        // the writes must come after it.
        gpu::subpassDependency(VK_SUBPASS_EXTERNAL, 0, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, 0,
                               VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT),
        // Screenshots copy the image right after the pass.
        gpu::colorToTransferDependency()};
    pass_ = gpu::createRenderPass(ctx_, d);
}

void Display::initImGui() {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // no imgui.ini in whatever folder the viewer was started from
    ImGui::StyleColorsDark();
    // The backend's own font-atlas descriptor set.
    const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = 1;
    pi.poolSizeCount = 1;
    pi.pPoolSizes = &size;
    VK_CHECK(vkCreateDescriptorPool(ctx_.device, &pi, nullptr, &imguiPool_));

    if (!ImGui_ImplGlfw_InitForVulkan(window_.handle(), true)) throw gpu::VulkanError("Dear ImGui: GLFW backend init failed");
    imguiGlfw_ = true;
    // VK_NO_PROTOTYPES: the backend gets its functions from our run-time loader.
    if (!ImGui_ImplVulkan_LoadFunctions(loadForImGui, ctx_.instance))
        throw gpu::VulkanError("Dear ImGui: a Vulkan function the backend needs is missing");
    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = ctx_.instance;
    info.PhysicalDevice = ctx_.physical;
    info.Device = ctx_.device;
    info.QueueFamily = ctx_.queueFamily;
    info.Queue = ctx_.queue;
    info.DescriptorPool = imguiPool_;
    info.Subpass = 0;
    // ImageCount only sizes the backend's ring of vertex buffers (one frame is in flight), so it
    // need not follow the swapchain through recreations.
    info.MinImageCount = 2;
    info.ImageCount = 3;
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    info.CheckVkResultFn = checkImGuiVk;
    if (!ImGui_ImplVulkan_Init(&info, pass_)) throw gpu::VulkanError("Dear ImGui: Vulkan backend init failed");
    imguiVulkan_ = true;

    VkCommandBuffer cmd = gpu::beginOneShot(ctx_);
    ImGui_ImplVulkan_CreateFontsTexture(cmd);
    gpu::submitAndWait(ctx_, cmd);
    ImGui_ImplVulkan_DestroyFontUploadObjects();
}

bool Display::prepare() {
    int w = 0, h = 0;
    window_.framebufferSize(w, h);
    if (w <= 0 || h <= 0 || window_.iconified()) return false;
    if (outOfDate_ || w != fbWidth_ || h != fbHeight_ || !swapchain_->valid()) {
        waitPreviousFrame();
        if (!swapchain_->recreate(uint32_t(w), uint32_t(h))) return false;
        fbWidth_ = w;
        fbHeight_ = h;
        outOfDate_ = false;
        ++recreations_;
    }
    return true;
}

void Display::waitPreviousFrame() { VK_CHECK(vkWaitForFences(ctx_.device, 1, &fence_, VK_TRUE, UINT64_MAX)); }

void Display::beginUi() {
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
}

bool Display::endFrame(Rgb8Image* screenshot) {
    ImGui::Render();
    ImDrawData* draw = ImGui::GetDrawData();
    uint32_t index = 0;
    const gpu::Swapchain::Status acquired = swapchain_->acquire(acquired_, index);
    if (acquired == gpu::Swapchain::Status::OutOfDate) {
        outOfDate_ = true;
        quads_->endFrame();
        return false;
    }
    if (acquired == gpu::Swapchain::Status::Suboptimal) outOfDate_ = true;  // draw this one, then recreate

    const VkExtent2D e = swapchain_->extent();
    const bool shoot = screenshot && swapchain_->canReadBack();
    const VkDeviceSize shotBytes = VkDeviceSize(e.width) * e.height * 4;
    if (shoot && (!readback_->buffer || readback_->size < shotBytes)) {
        readback_.reset();
        readback_ = gpu::OwnedBuffer(ctx_, gpu::createBuffer(ctx_, shotBytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                                              gpu::MemoryUse::Readback));
    }

    VK_CHECK(vkResetCommandPool(ctx_.device, pool_, 0));  // the pool holds only this buffer
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(cmd_, &bi));
    quads_->recordUploads(cmd_);
    VkClearValue clear{};
    clear.color = {{0.09f, 0.09f, 0.1f, 1.0f}};
    VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rp.renderPass = pass_;
    rp.framebuffer = swapchain_->framebuffer(index);
    rp.renderArea = {{0, 0}, e};
    rp.clearValueCount = 1;
    rp.pClearValues = &clear;
    vkCmdBeginRenderPass(cmd_, &rp, VK_SUBPASS_CONTENTS_INLINE);
    quads_->beginPass(cmd_, e, draw->DisplaySize);
    ImGui_ImplVulkan_RenderDrawData(draw, cmd_);
    vkCmdEndRenderPass(cmd_);
    quads_->endFrame();
    if (shoot) gpu::recordSwapchainReadback(cmd_, swapchain_->image(index), e, readback_->buffer);
    VK_CHECK(vkEndCommandBuffer(cmd_));

    const VkPipelineStageFlags waitStage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    VkSemaphore done = swapchain_->renderDone(index);
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.waitSemaphoreCount = 1;
    si.pWaitSemaphores = &acquired_;
    si.pWaitDstStageMask = &waitStage;
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd_;
    si.signalSemaphoreCount = 1;
    si.pSignalSemaphores = &done;
    VK_CHECK(vkResetFences(ctx_.device, 1, &fence_));
    VK_CHECK(vkQueueSubmit(ctx_.queue, 1, &si, fence_));
    const gpu::Swapchain::Status presented = swapchain_->present(index, done);
    if (presented != gpu::Swapchain::Status::Ok) outOfDate_ = true;

    if (shoot) {
        waitPreviousFrame();
        std::vector<uint8_t> bgra(static_cast<size_t>(shotBytes));
        gpu::readbackFromBuffer(ctx_, readback_.get(), bgra.data(), bgra.size());
        *screenshot = Rgb8Image(int(e.width), int(e.height));
        const bool bgr = swapchain_->bgr();
        for (size_t k = 0; k < size_t(e.width) * e.height; ++k) {
            screenshot->pixels[3 * k + 0] = bgra[4 * k + (bgr ? 2 : 0)];
            screenshot->pixels[3 * k + 1] = bgra[4 * k + 1];
            screenshot->pixels[3 * k + 2] = bgra[4 * k + (bgr ? 0 : 2)];
        }
    }
    return presented != gpu::Swapchain::Status::OutOfDate;
}

}  // namespace envlight::view
