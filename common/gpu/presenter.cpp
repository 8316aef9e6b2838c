#include "common/gpu/presenter.hpp"

#include "common/gpu/check.hpp"

namespace voltune {

namespace {

vk::Semaphore make_semaphore(const vk::Device& device, const char* name) {
  VkSemaphoreCreateInfo ci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  VkSemaphore s = VK_NULL_HANDLE;
  vk::vk_check(vkCreateSemaphore(device.get(), &ci, nullptr, &s), "vkCreateSemaphore");
  device.set_name(VK_OBJECT_TYPE_SEMAPHORE, s, name);
  return vk::Semaphore(device.get(), s);
}

void transition(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to, VkAccessFlags src_access,
                VkAccessFlags dst_access) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = src_access;
  b.dstAccessMask = dst_access;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                       VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr, 1, &b);
}

}  // namespace

Presenter::Presenter(vk::Device& device, Window& window, VkSurfaceKHR surface, bool vsync)
    : device_(device),
      window_(window),
      surface_(surface),
      vsync_(vsync),
      commands_(device, "present.commands"),
      acquired_(make_semaphore(device, "present.acquired")),
      ready_(make_semaphore(device, "present.ready")) {
  recreate_swapchain();
}

Presenter::~Presenter() {
  device_.wait_idle();
  swapchain_ = vk::Swapchain();
  vkDestroySurfaceKHR(device_.instance(), surface_, nullptr);
}

void Presenter::recreate_swapchain() {
  device_.wait_idle();
  const auto [w, h] = window_.framebuffer_size();
  vk::Swapchain next(device_, surface_, {std::max(w, 1u), std::max(h, 1u)}, vsync_, swapchain_.get());
  swapchain_ = std::move(next);
}

void Presenter::present(VkBuffer buffer, VkDeviceSize offset, std::uint32_t width, std::uint32_t height) {
  if (!staging_ || staging_.extent().width != width || staging_.extent().height != height) {
    device_.wait_idle();
    staging_ = vk::create_image(device_, {VK_IMAGE_TYPE_2D, VK_FORMAT_R8G8B8A8_UNORM, {width, height, 1},
                                          VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                          "present.staging"});
  }
  std::optional<std::uint32_t> index = swapchain_.acquire(acquired_.get());
  if (!index) {
    recreate_swapchain();
    index = swapchain_.acquire(acquired_.get());
    if (!index) return;  // minimised or resizing: skip this frame
  }
  const VkImage target = swapchain_.image(*index);
  const VkExtent2D extent = swapchain_.extent();
  VkCommandBuffer cmd = commands_.begin();
  // The ray caster's upscale pass wrote `buffer` in an earlier submission.
  vk::memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                     VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
  transition(cmd, staging_.get(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
             VK_ACCESS_TRANSFER_WRITE_BIT);
  VkBufferImageCopy copy{};
  copy.bufferOffset = offset;
  copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  copy.imageExtent = {width, height, 1};
  vkCmdCopyBufferToImage(cmd, buffer, staging_.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
  transition(cmd, staging_.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
             VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT);
  transition(cmd, target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
             VK_ACCESS_TRANSFER_WRITE_BIT);
  VkImageBlit blit{};
  blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  blit.srcOffsets[1] = {static_cast<std::int32_t>(width), static_cast<std::int32_t>(height), 1};
  blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  blit.dstOffsets[1] = {static_cast<std::int32_t>(extent.width), static_cast<std::int32_t>(extent.height), 1};
  vkCmdBlitImage(cmd, staging_.get(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target,
                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_LINEAR);
  VkImageMemoryBarrier to_present{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  to_present.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  to_present.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
  to_present.newLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
  to_present.srcQueueFamilyIndex = to_present.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  to_present.image = target;
  to_present.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0, 0, nullptr, 0,
                       nullptr, 1, &to_present);
  commands_.submit_and_wait(acquired_.get(), VK_PIPELINE_STAGE_TRANSFER_BIT, ready_.get());
  if (!swapchain_.present(device_.queue(), *index, ready_.get())) recreate_swapchain();
  ++frames_;
}

}  // namespace voltune
