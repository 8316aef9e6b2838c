#pragma once
// A render pass with one colour attachment and one subpass, and the
// framebuffers for it: what a UI drawn with the graphics pipeline needs (the
// head's GUI). The ray caster itself is compute only.
#include <span>
#include <string>

#include <vulkan/vulkan.h>

#include "common/gpu/device.hpp"
#include "common/gpu/handle.hpp"

namespace voltune::vk {

struct ColourPassInfo {
  VkFormat format = VK_FORMAT_UNDEFINED;
  VkAttachmentLoadOp load = VK_ATTACHMENT_LOAD_OP_CLEAR;  // the colour is always stored
  VkImageLayout initial_layout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImageLayout final_layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  std::span<const VkSubpassDependency> dependencies;  // to and from VK_SUBPASS_EXTERNAL
  std::string name;
};

// Throws VulkanError when creation fails.
RenderPass create_colour_pass(const Device& device, const ColourPassInfo& info);

// A framebuffer of `view` for `render_pass` (or any pass compatible with it).
// Throws VulkanError when creation fails.
Framebuffer create_framebuffer(const Device& device, VkRenderPass render_pass, VkImageView view, VkExtent2D extent,
                               const std::string& name);

}  // namespace voltune::vk
