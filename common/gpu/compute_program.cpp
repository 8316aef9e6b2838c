#include "common/gpu/compute_program.hpp"

#include <algorithm>
#include <cassert>

#include "common/gpu/check.hpp"

namespace voltune::vk {

ComputeProgram::ComputeProgram(const Device& device, std::span<const std::uint32_t> spirv,
                               std::span<const BindingDecl> bindings, std::vector<std::uint32_t> spec_ids,
                               std::uint32_t push_constant_bytes, std::string name)
    : device_(&device),
      name_(std::move(name)),
      bindings_(bindings.begin(), bindings.end()),
      spec_ids_(std::move(spec_ids)) {
  VkDevice dev = device.get();
  VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  mi.codeSize = spirv.size_bytes();
  mi.pCode = spirv.data();
  VkShaderModule module = VK_NULL_HANDLE;
  vk_check(vkCreateShaderModule(dev, &mi, nullptr, &module), "vkCreateShaderModule");
  module_ = ShaderModule(dev, module);
  device.set_name(VK_OBJECT_TYPE_SHADER_MODULE, module, name_ + ".module");

  std::vector<VkDescriptorSetLayoutBinding> layout_bindings;
  std::map<VkDescriptorType, std::uint32_t> type_counts;
  for (const auto& b : bindings_) {
    layout_bindings.push_back({b.binding, b.type, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr});
    ++type_counts[b.type];
  }
  VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  li.bindingCount = static_cast<std::uint32_t>(layout_bindings.size());
  li.pBindings = layout_bindings.data();
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  vk_check(vkCreateDescriptorSetLayout(dev, &li, nullptr, &set_layout), "vkCreateDescriptorSetLayout");
  set_layout_ = DescriptorSetLayout(dev, set_layout);
  device.set_name(VK_OBJECT_TYPE_DESCRIPTOR_SET_LAYOUT, set_layout, name_ + ".set_layout");

  VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_constant_bytes};
  VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pli.setLayoutCount = 1;
  pli.pSetLayouts = &set_layout;
  pli.pushConstantRangeCount = push_constant_bytes > 0 ? 1 : 0;
  pli.pPushConstantRanges = &push;
  VkPipelineLayout pipeline_layout = VK_NULL_HANDLE;
  vk_check(vkCreatePipelineLayout(dev, &pli, nullptr, &pipeline_layout), "vkCreatePipelineLayout");
  layout_ = PipelineLayout(dev, pipeline_layout);
  device.set_name(VK_OBJECT_TYPE_PIPELINE_LAYOUT, pipeline_layout, name_ + ".layout");

  std::vector<VkDescriptorPoolSize> sizes;
  for (auto [type, count] : type_counts) sizes.push_back({type, count});
  VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pi.maxSets = 1;
  pi.poolSizeCount = static_cast<std::uint32_t>(sizes.size());
  pi.pPoolSizes = sizes.data();
  VkDescriptorPool pool = VK_NULL_HANDLE;
  vk_check(vkCreateDescriptorPool(dev, &pi, nullptr, &pool), "vkCreateDescriptorPool");
  pool_ = DescriptorPool(dev, pool);
  device.set_name(VK_OBJECT_TYPE_DESCRIPTOR_POOL, pool, name_ + ".pool");

  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorPool = pool;
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &set_layout;
  vk_check(vkAllocateDescriptorSets(dev, &ai, &set_), "vkAllocateDescriptorSets");
  device.set_name(VK_OBJECT_TYPE_DESCRIPTOR_SET, set_, name_ + ".set");
}

VkPipeline ComputeProgram::pipeline(const std::vector<std::uint32_t>& spec_values) {
  assert(spec_values.size() == spec_ids_.size());
  if (auto it = pipelines_.find(spec_values); it != pipelines_.end()) return it->second.get();
  std::vector<VkSpecializationMapEntry> entries;
  for (std::size_t i = 0; i < spec_ids_.size(); ++i) {
    entries.push_back({spec_ids_[i], static_cast<std::uint32_t>(i * sizeof(std::uint32_t)), sizeof(std::uint32_t)});
  }
  VkSpecializationInfo spec{};
  spec.mapEntryCount = static_cast<std::uint32_t>(entries.size());
  spec.pMapEntries = entries.data();
  spec.dataSize = spec_values.size() * sizeof(std::uint32_t);
  spec.pData = spec_values.data();

  VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  ci.stage.module = module_.get();
  ci.stage.pName = "main";
  ci.stage.pSpecializationInfo = entries.empty() ? nullptr : &spec;
  ci.layout = layout_.get();
  VkPipeline p = VK_NULL_HANDLE;
  vk_check(vkCreateComputePipelines(device_->get(), VK_NULL_HANDLE, 1, &ci, nullptr, &p),
           ("vkCreateComputePipelines for " + name_).c_str());
  std::string label = name_;
  for (auto v : spec_values) label += "." + std::to_string(v);
  device_->set_name(VK_OBJECT_TYPE_PIPELINE, p, label);
  return pipelines_.emplace(spec_values, Pipeline(device_->get(), p)).first->second.get();
}

VkDescriptorType ComputeProgram::type_of(std::uint32_t binding) const {
  const auto it = std::find_if(bindings_.begin(), bindings_.end(),
                               [binding](const BindingDecl& b) { return b.binding == binding; });
  assert(it != bindings_.end());
  return it->type;
}

void ComputeProgram::bind_buffer(std::uint32_t binding, VkBuffer buffer, VkDeviceSize size) {
  VkDescriptorBufferInfo info{buffer, 0, size};
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = set_;
  w.dstBinding = binding;
  w.descriptorCount = 1;
  w.descriptorType = type_of(binding);
  w.pBufferInfo = &info;
  vkUpdateDescriptorSets(device_->get(), 1, &w, 0, nullptr);
}

void ComputeProgram::bind_image(std::uint32_t binding, VkImageView view, VkSampler sampler) {
  VkDescriptorImageInfo info{sampler, view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = set_;
  w.dstBinding = binding;
  w.descriptorCount = 1;
  w.descriptorType = type_of(binding);
  w.pImageInfo = &info;
  vkUpdateDescriptorSets(device_->get(), 1, &w, 0, nullptr);
}

}  // namespace voltune::vk
