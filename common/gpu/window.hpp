#pragma once
// A GLFW window with a Vulkan surface: fullscreen on a given monitor (the
// projector of a display node) or a plain window. Only window-mode code uses
// this; headless paths never initialise GLFW.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "common/result.hpp"

struct GLFWwindow;

namespace voltune {

struct WindowOptions {
  std::string title = "voltune";
  std::uint32_t width = 1280, height = 720;  // windowed size (ignored fullscreen)
  int monitor = -1;                          // >= 0: fullscreen on that monitor
  bool resizable = true;
};

class Window {
 public:
  // Initialises GLFW on first use; fails with a message when there is no
  // display or no Vulkan-capable GLFW.
  static Result<std::unique_ptr<Window>> create(const WindowOptions& options);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  // Instance extensions GLFW needs for surfaces (call after create()).
  static std::vector<const char*> required_instance_extensions();
  // Creates the surface on `instance`; the caller owns it (a vk::Surface, or
  // the Presenter) and destroys it before the instance.
  VkSurfaceKHR create_surface(VkInstance instance) const;

  GLFWwindow* handle() const { return window_; }
  bool should_close() const;
  void poll_events() const;
  // Framebuffer size in pixels.
  std::pair<std::uint32_t, std::uint32_t> framebuffer_size() const;

 private:
  Window() = default;
  GLFWwindow* window_ = nullptr;
};

}  // namespace voltune
