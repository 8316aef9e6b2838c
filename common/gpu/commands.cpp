#include "common/gpu/commands.hpp"

#include <cstring>
#include <utility>

#include "common/gpu/buffer.hpp"
#include "common/gpu/check.hpp"

namespace voltune::vk {

CommandContext::CommandContext(const Device& device, const std::string& name)
    : device_(device.get()), pool_(device.command_pool()), queue_(device.queue()) {
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = pool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  vk_check(vkAllocateCommandBuffers(device_, &ai, &cmd_), "vkAllocateCommandBuffers");
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence fence = VK_NULL_HANDLE;
  vk_check(vkCreateFence(device_, &fi, nullptr, &fence), "vkCreateFence");
  fence_ = Fence(device_, fence);
  device.set_name(VK_OBJECT_TYPE_COMMAND_BUFFER, cmd_, name);
  device.set_name(VK_OBJECT_TYPE_FENCE, fence, name + ".fence");
}

CommandContext::CommandContext(CommandContext&& o) noexcept
    : device_(std::exchange(o.device_, VK_NULL_HANDLE)),
      pool_(std::exchange(o.pool_, VK_NULL_HANDLE)),
      queue_(std::exchange(o.queue_, VK_NULL_HANDLE)),
      cmd_(std::exchange(o.cmd_, VK_NULL_HANDLE)),
      fence_(std::move(o.fence_)) {}

CommandContext& CommandContext::operator=(CommandContext&& o) noexcept {
  if (this != &o) {
    destroy();
    device_ = std::exchange(o.device_, VK_NULL_HANDLE);
    pool_ = std::exchange(o.pool_, VK_NULL_HANDLE);
    queue_ = std::exchange(o.queue_, VK_NULL_HANDLE);
    cmd_ = std::exchange(o.cmd_, VK_NULL_HANDLE);
    fence_ = std::move(o.fence_);
  }
  return *this;
}

CommandContext::~CommandContext() { destroy(); }

void CommandContext::destroy() {
  if (cmd_ != VK_NULL_HANDLE) vkFreeCommandBuffers(device_, pool_, 1, &cmd_);
  cmd_ = VK_NULL_HANDLE;
  fence_.reset();
}

VkCommandBuffer CommandContext::begin() {
  vk_check(vkResetCommandBuffer(cmd_, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vk_check(vkBeginCommandBuffer(cmd_, &bi), "vkBeginCommandBuffer");
  return cmd_;
}

void CommandContext::submit_and_wait(VkSemaphore wait_on, VkPipelineStageFlags wait_stage, VkSemaphore signal) {
  submit(wait_on, wait_stage, signal);
  wait();
}

void CommandContext::submit(VkSemaphore wait_on, VkPipelineStageFlags wait_stage, VkSemaphore signal) {
  vk_check(vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd_;
  if (wait_on != VK_NULL_HANDLE) {
    si.waitSemaphoreCount = 1;
    si.pWaitSemaphores = &wait_on;
    si.pWaitDstStageMask = &wait_stage;
  }
  if (signal != VK_NULL_HANDLE) {
    si.signalSemaphoreCount = 1;
    si.pSignalSemaphores = &signal;
  }
  VkFence fence = fence_.get();
  vk_check(vkResetFences(device_, 1, &fence), "vkResetFences");
  vk_check(vkQueueSubmit(queue_, 1, &si, fence), "vkQueueSubmit");
}

void CommandContext::wait() {
  VkFence fence = fence_.get();
  vk_check(vkWaitForFences(device_, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
}

void submit_and_wait(const Device& device, const std::function<void(VkCommandBuffer)>& record) {
  CommandContext ctx(device, "voltune.one_shot");
  record(ctx.begin());
  ctx.submit_and_wait();
}

Semaphore create_semaphore(const Device& device, const std::string& name) {
  VkSemaphoreCreateInfo ci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  VkSemaphore s = VK_NULL_HANDLE;
  vk_check(vkCreateSemaphore(device.get(), &ci, nullptr, &s), "vkCreateSemaphore");
  device.set_name(VK_OBJECT_TYPE_SEMAPHORE, s, name);
  return Semaphore(device.get(), s);
}

void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                   VkPipelineStageFlags src_stage, VkAccessFlags src_access, VkPipelineStageFlags dst_stage,
                   VkAccessFlags dst_access) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = src_access;
  b.dstAccessMask = dst_access;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

void memory_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
                    VkPipelineStageFlags dst_stage, VkAccessFlags dst_access) {
  VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  b.srcAccessMask = src_access;
  b.dstAccessMask = dst_access;
  vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 1, &b, 0, nullptr, 0, nullptr);
}

void upload_image(const Device& device, const Image& image, std::span<const std::byte> texels) {
  Buffer staging = create_buffer(device, {texels.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                          MemoryDomain::Upload, "voltune.staging"});
  std::memcpy(staging.mapped(), texels.data(), texels.size());
  staging.flush();
  submit_and_wait(device, [&](VkCommandBuffer cmd) {
    image_barrier(cmd, image.get(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                  VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = image.extent();
    vkCmdCopyBufferToImage(cmd, staging.get(), image.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    image_barrier(cmd, image.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                  VK_ACCESS_SHADER_READ_BIT);
  });
}

}  // namespace voltune::vk
