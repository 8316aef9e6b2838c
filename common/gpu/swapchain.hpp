#pragma once
// A swapchain for a surface, images usable as blit destinations. Recreated
// by the owner when acquire or present reports it out of date.
#include <cstdint>
#include <optional>
#include <vector>

#include <vulkan/vulkan.h>

#include "common/gpu/device.hpp"

namespace voltune::vk {

class Swapchain {
 public:
  Swapchain() = default;
  // Throws VulkanError when the surface cannot take blits or creation fails.
  Swapchain(const Device& device, VkSurfaceKHR surface, VkExtent2D wanted, bool vsync,
            VkSwapchainKHR old = VK_NULL_HANDLE);
  Swapchain(const Swapchain&) = delete;
  Swapchain& operator=(const Swapchain&) = delete;
  Swapchain(Swapchain&& other) noexcept;
  Swapchain& operator=(Swapchain&& other) noexcept;
  ~Swapchain();

  VkSwapchainKHR get() const { return swapchain_; }
  VkExtent2D extent() const { return extent_; }
  VkFormat format() const { return format_; }
  VkImage image(std::uint32_t index) const { return images_[index]; }
  std::size_t image_count() const { return images_.size(); }

  // Index of the next image, signalling `acquired`; nullopt when out of date.
  std::optional<std::uint32_t> acquire(VkSemaphore acquired) const;
  // Presents `index` after `ready`; false when out of date / suboptimal.
  bool present(VkQueue queue, std::uint32_t index, VkSemaphore ready) const;

 private:
  void destroy();
  VkDevice device_ = VK_NULL_HANDLE;
  VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
  VkExtent2D extent_{0, 0};
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  std::vector<VkImage> images_;
};

}  // namespace voltune::vk
