#pragma once
// A sampled image (1D or 3D here) with its memory and one view. Created
// through create_image; contents arrive by upload_image (commands.hpp).
#include <cstdint>
#include <string>

#include <vulkan/vulkan.h>

#include "common/gpu/device.hpp"

namespace voltune::vk {

struct ImageInfo {
  VkImageType type = VK_IMAGE_TYPE_3D;
  VkFormat format = VK_FORMAT_R8_UNORM;
  VkExtent3D extent{1, 1, 1};
  VkImageUsageFlags usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  std::string name;
};

class Image {
 public:
  Image() = default;
  Image(const Image&) = delete;
  Image& operator=(const Image&) = delete;
  Image(Image&& other) noexcept;
  Image& operator=(Image&& other) noexcept;
  ~Image();

  VkImage get() const { return image_; }
  VkImageView view() const { return view_; }  // VK_NULL_HANDLE for transfer-only images
  VkFormat format() const { return format_; }
  VkExtent3D extent() const { return extent_; }
  explicit operator bool() const { return image_ != VK_NULL_HANDLE; }

 private:
  friend Image create_image(const Device& device, const ImageInfo& info);
  void destroy();

  VkDevice device_ = VK_NULL_HANDLE;
  VkImage image_ = VK_NULL_HANDLE;
  VkImageView view_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkExtent3D extent_{0, 0, 0};
};

// Throws VulkanError when creation or allocation fails.
Image create_image(const Device& device, const ImageInfo& info);

struct SamplerInfo {
  VkFilter filter = VK_FILTER_LINEAR;
  VkSamplerAddressMode address = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  std::string name;
};
Sampler create_sampler(const Device& device, const SamplerInfo& info);

}  // namespace voltune::vk
