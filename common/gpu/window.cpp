#include "common/gpu/window.hpp"

#include <memory>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include "common/gpu/check.hpp"

namespace voltune {

namespace {
std::string glfw_error() {
  const char* text = nullptr;
  glfwGetError(&text);
  return text != nullptr ? text : "unknown GLFW error";
}
}  // namespace

Result<std::unique_ptr<Window>> Window::create(const WindowOptions& o) {
  if (glfwInit() != GLFW_TRUE) return make_error("cannot open a window: " + glfw_error());
  if (glfwVulkanSupported() != GLFW_TRUE) return make_error("GLFW finds no Vulkan loader for windows");
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_RESIZABLE, o.resizable ? GLFW_TRUE : GLFW_FALSE);
  GLFWmonitor* monitor = nullptr;
  int width = static_cast<int>(o.width), height = static_cast<int>(o.height);
  if (o.monitor >= 0) {
    int count = 0;
    GLFWmonitor** monitors = glfwGetMonitors(&count);
    if (o.monitor >= count) {
      return make_error("monitor " + std::to_string(o.monitor) + " does not exist (" + std::to_string(count) +
                        " connected)");
    }
    monitor = monitors[o.monitor];
    const GLFWvidmode* mode = glfwGetVideoMode(monitor);
    width = mode->width;
    height = mode->height;
  }
  auto w = std::unique_ptr<Window>(new Window());
  w->window_ = glfwCreateWindow(width, height, o.title.c_str(), monitor, nullptr);
  if (w->window_ == nullptr) return make_error("cannot create a window: " + glfw_error());
  return w;
}

Window::~Window() {
  if (window_ != nullptr) glfwDestroyWindow(window_);
  glfwTerminate();
}

std::vector<const char*> Window::required_instance_extensions() {
  std::uint32_t count = 0;
  const char** names = glfwGetRequiredInstanceExtensions(&count);
  return std::vector<const char*>(names, names + count);
}

VkSurfaceKHR Window::create_surface(VkInstance instance) const {
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  vk::vk_check(glfwCreateWindowSurface(instance, window_, nullptr, &surface), "glfwCreateWindowSurface");
  return surface;
}

bool Window::should_close() const { return glfwWindowShouldClose(window_) == GLFW_TRUE; }

void Window::poll_events() const { glfwPollEvents(); }

std::pair<std::uint32_t, std::uint32_t> Window::framebuffer_size() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  return {static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h)};
}

}  // namespace voltune
