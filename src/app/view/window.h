// The viewer's GLFW window (no client API: Vulkan renders into it): creation, the Vulkan
// surface, and the input GLFW delivers by callback (wheel, dropped files), queued until the
// main loop takes them. Buttons and the cursor are polled.
#pragma once

#include <string>
#include <vector>

#include "gpu/vk/loader.h"  // vulkan.h before glfw3.h: declares glfwCreateWindowSurface

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace envlight::view {

class Window {
public:
    // Throws app::NoDisplay when there is no display, gpu::VulkanUnavailable when GLFW finds no
    // Vulkan loader.
    Window(int width, int height, const std::string& title);
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    // The instance extensions the surface needs (VK_KHR_surface + the platform's).
    static std::vector<std::string> requiredInstanceExtensions();
    // Throws gpu::VulkanError.
    VkSurfaceKHR createSurface(VkInstance instance);

    GLFWwindow* handle() const { return window_; }
    void framebufferSize(int& width, int& height) const;
    bool iconified() const;
    bool shouldClose() const;

    double takeScroll();                    // wheel steps since the last call (+ = away from user)
    std::vector<std::string> takeDrops();   // paths dropped on the window since the last call

private:
    static void onScroll(GLFWwindow* w, double dx, double dy);
    static void onDrop(GLFWwindow* w, int count, const char** paths);
    GLFWwindow* window_ = nullptr;
    double scroll_ = 0;
    std::vector<std::string> drops_;
};

}  // namespace envlight::view
