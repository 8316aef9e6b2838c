#include "common/gpu/swapchain.hpp"

#include <algorithm>
#include <utility>

#include "common/gpu/check.hpp"

namespace voltune::vk {

Swapchain::Swapchain(const Device& device, VkSurfaceKHR surface, const SwapchainInfo& info, VkSwapchainKHR old)
    : device_(device.get()) {
  VkSurfaceCapabilitiesKHR caps;
  vk_check(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(device.physical(), surface, &caps),
           "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
  if ((caps.supportedUsageFlags & info.usage) != info.usage) {
    const bool transfers = (info.usage & VK_IMAGE_USAGE_TRANSFER_DST_BIT) != 0 &&
                           (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT) == 0;
    throw VulkanError(transfers ? "the window surface does not accept blits or clears (" + info.name + ")"
                                : "the window surface lacks an image usage " + info.name + " needs",
                      VK_ERROR_FEATURE_NOT_PRESENT);
  }
  usage_ = info.usage | (info.optional_usage & caps.supportedUsageFlags);
  std::uint32_t n = 0;
  vkGetPhysicalDeviceSurfaceFormatsKHR(device.physical(), surface, &n, nullptr);
  std::vector<VkSurfaceFormatKHR> formats(n);
  vkGetPhysicalDeviceSurfaceFormatsKHR(device.physical(), surface, &n, formats.data());
  VkSurfaceFormatKHR chosen = formats.empty() ? VkSurfaceFormatKHR{} : formats[0];
  for (const auto& f : formats) {
    // UNORM, not SRGB: the ray caster's colours (and ImGui's) are display values already.
    if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) {
      chosen = f;
      break;
    }
  }
  format_ = chosen.format;
  extent_ = caps.currentExtent.width != UINT32_MAX
                ? caps.currentExtent
                : VkExtent2D{std::clamp(info.wanted.width, caps.minImageExtent.width, caps.maxImageExtent.width),
                             std::clamp(info.wanted.height, caps.minImageExtent.height, caps.maxImageExtent.height)};
  std::uint32_t modes_n = 0;
  vkGetPhysicalDeviceSurfacePresentModesKHR(device.physical(), surface, &modes_n, nullptr);
  std::vector<VkPresentModeKHR> modes(modes_n);
  vkGetPhysicalDeviceSurfacePresentModesKHR(device.physical(), surface, &modes_n, modes.data());
  present_mode_ = VK_PRESENT_MODE_FIFO_KHR;  // always available
  if (!info.vsync) {
    for (VkPresentModeKHR m : info.unsynced_modes) {
      if (std::find(modes.begin(), modes.end(), m) != modes.end()) {
        present_mode_ = m;
        break;
      }
    }
  }

  VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  ci.surface = surface;
  ci.minImageCount = std::max(caps.minImageCount + info.extra_images, 2u);
  if (caps.maxImageCount > 0) ci.minImageCount = std::min(ci.minImageCount, caps.maxImageCount);
  ci.imageFormat = chosen.format;
  ci.imageColorSpace = chosen.colorSpace;
  ci.imageExtent = extent_;
  ci.imageArrayLayers = 1;
  ci.imageUsage = usage_;
  ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ci.preTransform = caps.currentTransform;
  ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  ci.presentMode = present_mode_;
  ci.clipped = VK_TRUE;
  ci.oldSwapchain = old;
  vk_check(vkCreateSwapchainKHR(device_, &ci, nullptr, &swapchain_), "vkCreateSwapchainKHR");
  device.set_name(VK_OBJECT_TYPE_SWAPCHAIN_KHR, swapchain_, info.name);
  std::uint32_t count = 0;
  vkGetSwapchainImagesKHR(device_, swapchain_, &count, nullptr);
  images_.resize(count);
  vkGetSwapchainImagesKHR(device_, swapchain_, &count, images_.data());
  if ((usage_ & VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT) == 0) return;
  for (std::uint32_t i = 0; i < count; ++i) {
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = images_[i];
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = format_;
    vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageView view = VK_NULL_HANDLE;
    vk_check(vkCreateImageView(device_, &vi, nullptr, &view), "vkCreateImageView");
    views_.emplace_back(device_, view);
    device.set_name(VK_OBJECT_TYPE_IMAGE_VIEW, view, info.name + ".view[" + std::to_string(i) + "]");
  }
}

Swapchain::Swapchain(Swapchain&& o) noexcept
    : device_(std::exchange(o.device_, VK_NULL_HANDLE)),
      swapchain_(std::exchange(o.swapchain_, VK_NULL_HANDLE)),
      extent_(o.extent_),
      format_(o.format_),
      present_mode_(o.present_mode_),
      usage_(o.usage_),
      images_(std::move(o.images_)),
      views_(std::move(o.views_)) {}

Swapchain& Swapchain::operator=(Swapchain&& o) noexcept {
  if (this != &o) {
    destroy();
    device_ = std::exchange(o.device_, VK_NULL_HANDLE);
    swapchain_ = std::exchange(o.swapchain_, VK_NULL_HANDLE);
    extent_ = o.extent_;
    format_ = o.format_;
    present_mode_ = o.present_mode_;
    usage_ = o.usage_;
    images_ = std::move(o.images_);
    views_ = std::move(o.views_);
  }
  return *this;
}

Swapchain::~Swapchain() { destroy(); }

void Swapchain::destroy() {
  views_.clear();  // before the images they look at
  if (swapchain_ != VK_NULL_HANDLE) vkDestroySwapchainKHR(device_, swapchain_, nullptr);
  swapchain_ = VK_NULL_HANDLE;
  images_.clear();
}

std::optional<std::uint32_t> Swapchain::acquire(VkSemaphore acquired, bool* suboptimal) const {
  std::uint32_t index = 0;
  const VkResult r = vkAcquireNextImageKHR(device_, swapchain_, UINT64_MAX, acquired, VK_NULL_HANDLE, &index);
  if (r == VK_ERROR_OUT_OF_DATE_KHR) return std::nullopt;
  if (r != VK_SUBOPTIMAL_KHR) vk_check(r, "vkAcquireNextImageKHR");
  if (suboptimal != nullptr) *suboptimal = r == VK_SUBOPTIMAL_KHR;
  return index;
}

bool Swapchain::present(VkQueue queue, std::uint32_t index, VkSemaphore ready) const {
  VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  pi.waitSemaphoreCount = 1;
  pi.pWaitSemaphores = &ready;
  pi.swapchainCount = 1;
  pi.pSwapchains = &swapchain_;
  pi.pImageIndices = &index;
  const VkResult r = vkQueuePresentKHR(queue, &pi);
  if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) return false;
  vk_check(r, "vkQueuePresentKHR");
  return true;
}

}  // namespace voltune::vk
