#pragma once
// A buffer with its own memory. Created through create_buffer with an intent
// (usage + MemoryDomain); host-visible domains stay mapped for their lifetime.
#include <cstdint>
#include <cstring>
#include <span>
#include <string>

#include <vulkan/vulkan.h>

#include "common/gpu/device.hpp"

namespace voltune::vk {

struct BufferInfo {
  VkDeviceSize size = 0;
  VkBufferUsageFlags usage = 0;
  MemoryDomain domain = MemoryDomain::Device;
  std::string name;  // debug name
};

class Buffer {
 public:
  Buffer() = default;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  Buffer(Buffer&& other) noexcept;
  Buffer& operator=(Buffer&& other) noexcept;
  ~Buffer();

  VkBuffer get() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  // Host pointer of Upload/Readback buffers; nullptr for Device buffers.
  void* mapped() const { return mapped_; }
  template <class T>
  T* mapped_as() const { return static_cast<T*>(mapped_); }
  // Make device writes visible to the host (no-op on coherent memory).
  void invalidate() const;
  // Make host writes visible to the device (no-op on coherent memory).
  void flush() const;

 private:
  friend Buffer create_buffer(const Device& device, const BufferInfo& info);
  void destroy();

  VkDevice device_ = VK_NULL_HANDLE;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
  bool coherent_ = true;
};

// Throws VulkanError when the allocation fails.
Buffer create_buffer(const Device& device, const BufferInfo& info);

}  // namespace voltune::vk
