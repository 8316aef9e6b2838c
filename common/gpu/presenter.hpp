#pragma once
// Shows a tile in a window: the ray caster's RGBA8 output buffer is copied
// to an image and blitted (scaled, format-converted) to the swapchain, all on
// the GPU, so presenting costs no host copy.
#include <cstdint>

#include <vulkan/vulkan.h>

#include "common/gpu/window.hpp"
#include "common/gpu/commands.hpp"
#include "common/gpu/device.hpp"
#include "common/gpu/handle.hpp"
#include "common/gpu/image.hpp"
#include "common/gpu/swapchain.hpp"

namespace voltune {

class Presenter {
 public:
  // Takes ownership of `surface` (created by `window` on `device`'s
  // instance; `device` must have been created for it) and destroys it with
  // itself. Destroy the presenter before the instance.
  Presenter(vk::Device& device, Window& window, VkSurfaceKHR surface, bool vsync = false);
  ~Presenter();
  Presenter(const Presenter&) = delete;
  Presenter& operator=(const Presenter&) = delete;

  // Presents `width` x `height` tightly packed RGBA8 pixels of `buffer`,
  // starting `offset` bytes in.
  void present(VkBuffer buffer, VkDeviceSize offset, std::uint32_t width, std::uint32_t height);
  std::uint64_t frames_presented() const { return frames_; }

 private:
  void recreate_swapchain();

  vk::Device& device_;
  Window& window_;
  vk::Surface surface_;  // before the swapchain: it goes after it
  bool vsync_;
  vk::Swapchain swapchain_;
  vk::CommandContext commands_;
  vk::Semaphore acquired_, ready_;
  vk::Image staging_;
  std::uint64_t frames_ = 0;
};

}  // namespace voltune
