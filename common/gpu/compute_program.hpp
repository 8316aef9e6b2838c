#pragma once
// A compute shader with its descriptor set layout (declared once, in a table
// of bindings), one descriptor set, and its pipelines: one per combination of
// specialization constants, created on first use and cached.
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "common/gpu/device.hpp"
#include "common/gpu/handle.hpp"

namespace voltune::vk {

struct BindingDecl {
  std::uint32_t binding;
  VkDescriptorType type;
  const char* name;
};

class ComputeProgram {
 public:
  ComputeProgram() = default;
  // `spirv` is the shader's words from the registry; `spec_ids` the
  // constant_id of each specialization value passed to pipeline() later.
  ComputeProgram(const Device& device, std::span<const std::uint32_t> spirv,
                 std::span<const BindingDecl> bindings, std::vector<std::uint32_t> spec_ids,
                 std::uint32_t push_constant_bytes, std::string name);

  // The pipeline for these specialization values (one per spec id, as
  // 32-bit words; bools are 0/1). Compiles on first use; throws on failure.
  VkPipeline pipeline(const std::vector<std::uint32_t>& spec_values);
  VkPipelineLayout layout() const { return layout_.get(); }
  VkDescriptorSet descriptor_set() const { return set_; }
  std::size_t pipelines_created() const { return pipelines_.size(); }

  void bind_buffer(std::uint32_t binding, VkBuffer buffer, VkDeviceSize size = VK_WHOLE_SIZE);
  void bind_image(std::uint32_t binding, VkImageView view, VkSampler sampler);

 private:
  VkDescriptorType type_of(std::uint32_t binding) const;

  const Device* device_ = nullptr;
  std::string name_;
  std::vector<BindingDecl> bindings_;
  std::vector<std::uint32_t> spec_ids_;
  ShaderModule module_;
  DescriptorSetLayout set_layout_;
  PipelineLayout layout_;
  DescriptorPool pool_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  std::map<std::vector<std::uint32_t>, Pipeline> pipelines_;
};

}  // namespace voltune::vk
