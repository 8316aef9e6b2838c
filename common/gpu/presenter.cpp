#include "common/gpu/presenter.hpp"

#include <algorithm>
#include <optional>

namespace voltune {

Presenter::Presenter(vk::Device& device, Window& window, VkSurfaceKHR surface, bool vsync)
    : device_(device),
      window_(window),
      surface_(device.instance(), surface),
      vsync_(vsync),
      commands_(device, "present.commands"),
      acquired_(vk::create_semaphore(device, "present.acquired")),
      ready_(vk::create_semaphore(device, "present.ready")) {
  recreate_swapchain();
}

Presenter::~Presenter() { device_.wait_idle(); }

void Presenter::recreate_swapchain() {
  device_.wait_idle();
  const auto [w, h] = window_.framebuffer_size();
  vk::SwapchainInfo info;
  info.wanted = {std::max(w, 1u), std::max(h, 1u)};
  info.vsync = vsync_;
  vk::Swapchain next(device_, surface_.get(), info, swapchain_.get());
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
  // What may have touched these images before: the previous frame's
  // transfers and the ray caster's compute pass.
  constexpr VkPipelineStageFlags kBefore = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
  vk::image_barrier(cmd, staging_.get(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, kBefore, 0,
                    VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
  VkBufferImageCopy copy{};
  copy.bufferOffset = offset;
  copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  copy.imageExtent = {width, height, 1};
  vkCmdCopyBufferToImage(cmd, buffer, staging_.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
  vk::image_barrier(cmd, staging_.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                    kBefore, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                    VK_ACCESS_TRANSFER_READ_BIT);
  vk::image_barrier(cmd, target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, kBefore, 0,
                    VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
  VkImageBlit blit{};
  blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  blit.srcOffsets[1] = {static_cast<std::int32_t>(width), static_cast<std::int32_t>(height), 1};
  blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  blit.dstOffsets[1] = {static_cast<std::int32_t>(extent.width), static_cast<std::int32_t>(extent.height), 1};
  vkCmdBlitImage(cmd, staging_.get(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target,
                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_LINEAR);
  vk::image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                    VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT,
                    0);
  commands_.submit_and_wait(acquired_.get(), VK_PIPELINE_STAGE_TRANSFER_BIT, ready_.get());
  if (!swapchain_.present(device_.queue(), *index, ready_.get())) recreate_swapchain();
  ++frames_;
}

}  // namespace voltune
