#include "common/gpu/image.hpp"

#include <utility>

#include "common/gpu/check.hpp"

namespace voltune::vk {

Image create_image(const Device& device, const ImageInfo& info) {
  Image img;
  img.device_ = device.get();
  img.format_ = info.format;
  img.extent_ = info.extent;
  VkImageCreateInfo ci{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ci.imageType = info.type;
  ci.format = info.format;
  ci.extent = info.extent;
  ci.mipLevels = 1;
  ci.arrayLayers = 1;
  ci.samples = VK_SAMPLE_COUNT_1_BIT;
  ci.tiling = VK_IMAGE_TILING_OPTIMAL;
  ci.usage = info.usage;
  ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ci.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  vk_check(vkCreateImage(img.device_, &ci, nullptr, &img.image_), ("vkCreateImage for " + info.name).c_str());
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(img.device_, img.image_, &req);
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = device.memory_type(req.memoryTypeBits, MemoryDomain::Device);
  vk_check(vkAllocateMemory(img.device_, &ai, nullptr, &img.memory_), ("vkAllocateMemory for " + info.name).c_str());
  vk_check(vkBindImageMemory(img.device_, img.image_, img.memory_, 0), "vkBindImageMemory");

  // Transfer-only images (blit sources) have no view.
  constexpr VkImageUsageFlags kViewUsages = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT |
                                            VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT |
                                            VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT |
                                            VK_IMAGE_USAGE_INPUT_ATTACHMENT_BIT;
  device.set_name(VK_OBJECT_TYPE_IMAGE, img.image_, info.name);
  device.set_name(VK_OBJECT_TYPE_DEVICE_MEMORY, img.memory_, info.name + ".memory");
  if ((info.usage & kViewUsages) == 0) return img;
  VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vi.image = img.image_;
  vi.viewType = info.type == VK_IMAGE_TYPE_1D ? VK_IMAGE_VIEW_TYPE_1D
                : info.type == VK_IMAGE_TYPE_2D ? VK_IMAGE_VIEW_TYPE_2D
                                                : VK_IMAGE_VIEW_TYPE_3D;
  vi.format = info.format;
  vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vk_check(vkCreateImageView(img.device_, &vi, nullptr, &img.view_), "vkCreateImageView");
  device.set_name(VK_OBJECT_TYPE_IMAGE_VIEW, img.view_, info.name + ".view");
  return img;
}

Image::Image(Image&& o) noexcept
    : device_(std::exchange(o.device_, VK_NULL_HANDLE)),
      image_(std::exchange(o.image_, VK_NULL_HANDLE)),
      view_(std::exchange(o.view_, VK_NULL_HANDLE)),
      memory_(std::exchange(o.memory_, VK_NULL_HANDLE)),
      format_(o.format_),
      extent_(o.extent_) {}

Image& Image::operator=(Image&& o) noexcept {
  if (this != &o) {
    destroy();
    device_ = std::exchange(o.device_, VK_NULL_HANDLE);
    image_ = std::exchange(o.image_, VK_NULL_HANDLE);
    view_ = std::exchange(o.view_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
    format_ = o.format_;
    extent_ = o.extent_;
  }
  return *this;
}

Image::~Image() { destroy(); }

void Image::destroy() {
  if (view_ != VK_NULL_HANDLE) vkDestroyImageView(device_, view_, nullptr);
  if (image_ != VK_NULL_HANDLE) vkDestroyImage(device_, image_, nullptr);
  if (memory_ != VK_NULL_HANDLE) vkFreeMemory(device_, memory_, nullptr);
  view_ = VK_NULL_HANDLE;
  image_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
}

Sampler create_sampler(const Device& device, const SamplerInfo& info) {
  VkSamplerCreateInfo ci{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  ci.magFilter = info.filter;
  ci.minFilter = info.filter;
  ci.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  ci.addressModeU = ci.addressModeV = ci.addressModeW = info.address;
  ci.maxLod = 0.0f;
  ci.borderColor = VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK;
  VkSampler s = VK_NULL_HANDLE;
  vk_check(vkCreateSampler(device.get(), &ci, nullptr, &s), "vkCreateSampler");
  device.set_name(VK_OBJECT_TYPE_SAMPLER, s, info.name);
  return Sampler(device.get(), s);
}

}  // namespace voltune::vk
