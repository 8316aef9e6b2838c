#pragma once
// Command recording and submission: a reusable command buffer with its fence,
// a one-shot helper, semaphores, barriers, and image uploads through a
// staging buffer.
#include <cstddef>
#include <functional>
#include <span>
#include <string>

#include <vulkan/vulkan.h>

#include "common/gpu/device.hpp"
#include "common/gpu/image.hpp"

namespace voltune::vk {

// One primary command buffer and a fence, reused frame after frame.
class CommandContext {
 public:
  CommandContext() = default;
  CommandContext(const Device& device, const std::string& name);
  CommandContext(const CommandContext&) = delete;
  CommandContext& operator=(const CommandContext&) = delete;
  CommandContext(CommandContext&& other) noexcept;
  CommandContext& operator=(CommandContext&& other) noexcept;
  ~CommandContext();

  // Resets and begins recording.
  VkCommandBuffer begin();
  // Ends, submits to the device queue and blocks until the GPU finished;
  // optionally waits on / signals a semaphore (presentation).
  void submit_and_wait(VkSemaphore wait_on = VK_NULL_HANDLE,
                       VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VkSemaphore signal = VK_NULL_HANDLE);
  // The two halves of submit_and_wait, for work to queue in between (a
  // present): submit() ends and submits, wait() blocks until it finished.
  void submit(VkSemaphore wait_on = VK_NULL_HANDLE, VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_TRANSFER_BIT,
              VkSemaphore signal = VK_NULL_HANDLE);
  void wait();

 private:
  void destroy();
  VkDevice device_ = VK_NULL_HANDLE;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  Fence fence_;
};

// Records `record` into a fresh command buffer, submits it and waits.
void submit_and_wait(const Device& device, const std::function<void(VkCommandBuffer)>& record);

// Fills a sampled image (1 mip, 1 layer) with tightly packed texels and leaves
// it in SHADER_READ_ONLY_OPTIMAL for compute shaders.
void upload_image(const Device& device, const Image& image, std::span<const std::byte> texels);

// A binary semaphore with a debug name.
Semaphore create_semaphore(const Device& device, const std::string& name);

// The image barrier of the project: a layout transition of a colour image
// (its one mip and layer) or, with from == to, an execution and memory
// dependency between two uses of it.
void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                   VkPipelineStageFlags src_stage, VkAccessFlags src_access, VkPipelineStageFlags dst_stage,
                   VkAccessFlags dst_access);

// A compute-to-compute or compute-to-host memory barrier.
void memory_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
                    VkPipelineStageFlags dst_stage, VkAccessFlags dst_access);

}  // namespace voltune::vk
