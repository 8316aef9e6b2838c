#pragma once
// Vulkan calls that should not fail go through vk_check, which throws a
// VulkanError carrying the call and the VkResult's name.
#include <stdexcept>
#include <string>

#include <vulkan/vulkan.h>

namespace voltune::vk {

class VulkanError : public std::runtime_error {
 public:
  VulkanError(const std::string& what, VkResult result);
  VkResult result() const { return result_; }

 private:
  VkResult result_;
};

const char* result_name(VkResult result);

inline void vk_check(VkResult result, const char* what) {
  if (result != VK_SUCCESS) throw VulkanError(what, result);
}

}  // namespace voltune::vk
