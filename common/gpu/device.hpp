#pragma once
// The logical device the ray caster runs on: one compute queue, a command
// pool, the limits and features voltune relies on, debug naming, and the one
// place where memory types are chosen.
#include <cstdint>
#include <optional>
#include <string>

#include <vulkan/vulkan.h>

#include "common/result.hpp"
#include "common/gpu/device_selection.hpp"
#include "common/gpu/handle.hpp"
#include "common/gpu/instance.hpp"

namespace voltune::vk {

// Where a buffer lives, by intent (Granite's BufferDomain).
enum class MemoryDomain {
  Device,    // GPU-local, not mapped
  Upload,    // host-visible, written by the CPU
  Readback,  // host-visible, read by the CPU (cached where possible)
};

struct DeviceInfo {
  std::string name;
  DeviceKind kind = DeviceKind::Other;
  std::uint32_t vendor_id = 0;
  std::uint32_t device_id = 0;
  std::uint8_t uuid[VK_UUID_SIZE] = {};
  std::uint32_t subgroup_size = 0;
  float timestamp_period_ns = 0.0f;        // ns per tick
  std::uint32_t timestamp_valid_bits = 0;  // of the compute queue; 0 = no timestamps
  std::uint32_t max_image_dimension_3d = 0;
  bool calibrated_timestamps = false;      // VK_EXT_calibrated_timestamps enabled
  bool calibrated_monotonic = false;       // ... and it offers CLOCK_MONOTONIC
  bool can_present = false;                // created for a surface (swapchain enabled)
  std::uint64_t device_local_bytes = 0;    // size of the largest device-local memory heap
};

struct DeviceOptions {
  std::string request;  // --device / VOLTUNE_DEVICE; empty = automatic
  // When set, the queue must also do graphics (blits) and present to this
  // surface, and the swapchain extension is enabled.
  VkSurfaceKHR present_surface = VK_NULL_HANDLE;
};

class Device {
 public:
  // Picks a physical device (see device_selection.hpp) and creates the
  // logical device. Fails with a message listing the devices when none fits.
  static Result<Device> create(const Instance& instance, const DeviceOptions& options);

  Device() = default;
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;
  Device(Device&& other) noexcept;
  Device& operator=(Device&& other) noexcept;
  ~Device();

  VkDevice get() const { return device_; }
  VkPhysicalDevice physical() const { return physical_; }
  VkInstance instance() const { return instance_; }
  VkQueue queue() const { return queue_; }
  std::uint32_t queue_family() const { return queue_family_; }
  VkCommandPool command_pool() const { return command_pool_.get(); }
  const DeviceInfo& info() const { return info_; }

  // Index of a memory type for `domain` among `type_bits`; throws if none.
  std::uint32_t memory_type(std::uint32_t type_bits, MemoryDomain domain) const;
  bool memory_is_coherent(std::uint32_t memory_type_index) const;
  // True when `format` can be sampled with linear filtering as an optimal-tiling image.
  bool supports_linear_filter(VkFormat format) const;

  // Debug name shown by validation messages and tools; a no-op without debug utils.
  void set_name(VkObjectType type, std::uint64_t handle, const std::string& name) const;
  template <class T>
  void set_name(VkObjectType type, T handle, const std::string& name) const {
    set_name(type, reinterpret_cast<std::uint64_t>(handle), name);
  }

  void wait_idle() const;

 private:
  void destroy();

  VkInstance instance_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  std::uint32_t queue_family_ = 0;
  CommandPool command_pool_;
  DeviceInfo info_;
  VkPhysicalDeviceMemoryProperties memory_{};
  PFN_vkSetDebugUtilsObjectNameEXT set_object_name_ = nullptr;
};

}  // namespace voltune::vk
