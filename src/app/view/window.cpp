#include "app/view/window.h"

#include <string>

#include "app/common.h"
#include "gpu/vk/vk_check.h"

namespace envlight::view {

namespace {

std::string gLastGlfwError;

void onGlfwError(int code, const char* description) {
    gLastGlfwError = "GLFW error " + std::to_string(code) + ": " + (description ? description : "?");
}

}  // namespace

Window::Window(int width, int height, const std::string& title) {
    glfwSetErrorCallback(onGlfwError);
    if (!glfwInit())
        throw app::NoDisplay("no display is available to open a window on (" + gLastGlfwError +
                             "); set DISPLAY, or run it headless: xvfb-run -a -s \"-noreset -screen 0 1280x800x24\" envlight view ...");
    if (!glfwVulkanSupported()) {
        glfwTerminate();
        throw gpu::VulkanUnavailable("GLFW found no Vulkan loader for window surfaces");
    }
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!window_) {
        glfwTerminate();
        throw gpu::VulkanUnavailable("cannot create a " + std::to_string(width) + "x" + std::to_string(height) +
                                     " window (" + gLastGlfwError + ")");
    }
    glfwSetWindowUserPointer(window_, this);
    // Installed before Dear ImGui's backend, which chains to them.
    glfwSetScrollCallback(window_, onScroll);
    glfwSetDropCallback(window_, onDrop);
}

Window::~Window() {
    glfwDestroyWindow(window_);
    glfwTerminate();
}

std::vector<std::string> Window::requiredInstanceExtensions() {
    uint32_t n = 0;
    const char** names = glfwGetRequiredInstanceExtensions(&n);
    if (!names) throw gpu::VulkanUnavailable("no Vulkan surface support for this display (" + gLastGlfwError + ")");
    return std::vector<std::string>(names, names + n);
}

VkSurfaceKHR Window::createSurface(VkInstance instance) {
    VkSurfaceKHR surface = VK_NULL_HANDLE;
    VK_CHECK(glfwCreateWindowSurface(instance, window_, nullptr, &surface));
    return surface;
}

void Window::framebufferSize(int& width, int& height) const { glfwGetFramebufferSize(window_, &width, &height); }
bool Window::iconified() const { return glfwGetWindowAttrib(window_, GLFW_ICONIFIED) != 0; }
bool Window::shouldClose() const { return glfwWindowShouldClose(window_) != 0; }

double Window::takeScroll() {
    const double s = scroll_;
    scroll_ = 0;
    return s;
}

std::vector<std::string> Window::takeDrops() {
    std::vector<std::string> d;
    d.swap(drops_);
    return d;
}

void Window::onScroll(GLFWwindow* w, double, double dy) {
    static_cast<Window*>(glfwGetWindowUserPointer(w))->scroll_ += dy;
}

void Window::onDrop(GLFWwindow* w, int count, const char** paths) {
    auto* self = static_cast<Window*>(glfwGetWindowUserPointer(w));
    for (int i = 0; i < count; ++i) self->drops_.emplace_back(paths[i]);
}

}  // namespace envlight::view
