#pragma once
// A swapchain for a window surface, shared by the display's presenter (blits
// of the tile) and the head's GUI (a render pass over cleared and blitted
// images). Recreated by the owner when acquire or present reports it out of
// date: pass the old one's get() as `old`, then move the new one over it.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "common/gpu/device.hpp"
#include "common/gpu/handle.hpp"

namespace voltune::vk {

struct SwapchainInfo {
  // The size where the surface leaves it to the swapchain (clamped to the
  // surface's limits); otherwise the surface's current extent is taken.
  VkExtent2D wanted{1, 1};
  // FIFO; off: the first of `unsynced_modes` the surface offers, else FIFO.
  bool vsync = false;
  std::vector<VkPresentModeKHR> unsynced_modes{VK_PRESENT_MODE_IMMEDIATE_KHR};
  // Image usage the swapchain must have (creation throws without it) and
  // usage added where the surface allows it (see usage()).
  VkImageUsageFlags usage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  VkImageUsageFlags optional_usage = 0;
  // Images beyond the surface's minimum (at least 2 in all).
  std::uint32_t extra_images = 0;
  std::string name = "present.swapchain";  // debug name; views get name.view[i]
};

class Swapchain {
 public:
  Swapchain() = default;
  // Picks a UNORM 8-bit RGBA/BGRA format where offered (colours are display
  // values already). With COLOR_ATTACHMENT usage every image gets a view.
  // Throws VulkanError when the surface lacks `info.usage` or creation
  // fails; `old` is left as it was (retired only once the new one is made).
  Swapchain(const Device& device, VkSurfaceKHR surface, const SwapchainInfo& info,
            VkSwapchainKHR old = VK_NULL_HANDLE);
  Swapchain(const Swapchain&) = delete;
  Swapchain& operator=(const Swapchain&) = delete;
  Swapchain(Swapchain&& other) noexcept;
  Swapchain& operator=(Swapchain&& other) noexcept;
  ~Swapchain();

  VkSwapchainKHR get() const { return swapchain_; }
  VkExtent2D extent() const { return extent_; }
  VkFormat format() const { return format_; }
  VkPresentModeKHR present_mode() const { return present_mode_; }
  VkImageUsageFlags usage() const { return usage_; }  // info.usage plus the optional usage granted
  VkImage image(std::uint32_t index) const { return images_[index]; }
  VkImageView view(std::uint32_t index) const { return views_[index].get(); }  // COLOR_ATTACHMENT usage only
  std::size_t image_count() const { return images_.size(); }

  // Index of the next image, signalling `acquired`; nullopt when out of date.
  // `suboptimal`, when given, tells whether the image came with
  // VK_SUBOPTIMAL_KHR (usable, but recreate after presenting it).
  std::optional<std::uint32_t> acquire(VkSemaphore acquired, bool* suboptimal = nullptr) const;
  // Presents `index` after `ready`; false when out of date / suboptimal.
  bool present(VkQueue queue, std::uint32_t index, VkSemaphore ready) const;

 private:
  void destroy();
  VkDevice device_ = VK_NULL_HANDLE;
  VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
  VkExtent2D extent_{0, 0};
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkPresentModeKHR present_mode_ = VK_PRESENT_MODE_FIFO_KHR;
  VkImageUsageFlags usage_ = 0;
  std::vector<VkImage> images_;
  std::vector<ImageView> views_;
};

}  // namespace voltune::vk
