#pragma once
// The Vulkan instance, optionally with the Khronos validation layer and a
// debug messenger that counts every warning and error it reports (tests fail
// on any). Headless: no surface extensions are requested here.
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "common/result.hpp"

namespace voltune::vk {

// Worker threads of CPU Vulkan devices (LP_NUM_THREADS for llvmpipe): the
// user's setting, else 4 per core, set before the first instance is created.
std::uint32_t cpu_device_threads();


struct InstanceOptions {
  bool validation = false;
  std::vector<const char*> extra_extensions;  // e.g. surface extensions of a window
};

class Instance {
 public:
  // Fails (no throw) when there is no Vulkan loader/driver or the validation
  // layer was asked for and is not installed.
  static Result<Instance> create(const InstanceOptions& options);

  Instance() = default;
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;
  Instance(Instance&& other) noexcept;
  Instance& operator=(Instance&& other) noexcept;
  ~Instance();

  VkInstance get() const { return instance_; }
  bool validation_enabled() const { return messenger_ != VK_NULL_HANDLE; }
  bool debug_utils_enabled() const { return debug_utils_; }
  // Warnings and errors the validation layer reported so far.
  std::uint64_t validation_messages() const;
  std::string last_validation_message() const;

  struct MessageLog;  // shared with the messenger callback; stable address

 private:
  void destroy();

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  bool debug_utils_ = false;
  MessageLog* log_ = nullptr;
};

}  // namespace voltune::vk
