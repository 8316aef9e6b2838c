#include "common/gpu/render_pass.hpp"

#include <cstdint>

#include "common/gpu/check.hpp"

namespace voltune::vk {

RenderPass create_colour_pass(const Device& device, const ColourPassInfo& info) {
  VkAttachmentDescription colour{};
  colour.format = info.format;
  colour.samples = VK_SAMPLE_COUNT_1_BIT;
  colour.loadOp = info.load;
  colour.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  colour.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  colour.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  colour.initialLayout = info.initial_layout;
  colour.finalLayout = info.final_layout;
  VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &ref;
  VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  ci.attachmentCount = 1;
  ci.pAttachments = &colour;
  ci.subpassCount = 1;
  ci.pSubpasses = &subpass;
  ci.dependencyCount = static_cast<std::uint32_t>(info.dependencies.size());
  ci.pDependencies = info.dependencies.data();
  VkRenderPass pass = VK_NULL_HANDLE;
  vk_check(vkCreateRenderPass(device.get(), &ci, nullptr, &pass), "vkCreateRenderPass");
  device.set_name(VK_OBJECT_TYPE_RENDER_PASS, pass, info.name);
  return RenderPass(device.get(), pass);
}

Framebuffer create_framebuffer(const Device& device, VkRenderPass render_pass, VkImageView view, VkExtent2D extent,
                               const std::string& name) {
  VkFramebufferCreateInfo ci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  ci.renderPass = render_pass;
  ci.attachmentCount = 1;
  ci.pAttachments = &view;
  ci.width = extent.width;
  ci.height = extent.height;
  ci.layers = 1;
  VkFramebuffer framebuffer = VK_NULL_HANDLE;
  vk_check(vkCreateFramebuffer(device.get(), &ci, nullptr, &framebuffer), "vkCreateFramebuffer");
  device.set_name(VK_OBJECT_TYPE_FRAMEBUFFER, framebuffer, name);
  return Framebuffer(device.get(), framebuffer);
}

}  // namespace voltune::vk
