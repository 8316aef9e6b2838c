#include "head/gui/gui_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cfloat>
#include <cstring>

#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include "common/gpu/check.hpp"
#include "common/gpu/commands.hpp"
#include "common/gpu/device_selection.hpp"

namespace voltune::gui {

namespace {

void imgui_check(VkResult r) {
  if (r < 0) throw vk::VulkanError("Dear ImGui's Vulkan backend", r);
}

vk::Semaphore make_semaphore(VkDevice device) {
  VkSemaphoreCreateInfo ci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  VkSemaphore s = VK_NULL_HANDLE;
  vk::vk_check(vkCreateSemaphore(device, &ci, nullptr, &s), "vkCreateSemaphore");
  return vk::Semaphore(device, s);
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

bool format_has(VkPhysicalDevice physical, VkFormat format, VkFormatFeatureFlags features) {
  VkFormatProperties p;
  vkGetPhysicalDeviceFormatProperties(physical, format, &p);
  return (p.optimalTilingFeatures & features) == features;
}

constexpr float kBackground[3] = {kWindowBackground[0], kWindowBackground[1], kWindowBackground[2]};

}  // namespace

Result<std::unique_ptr<GuiRenderer>> GuiRenderer::create(Window& window, const RendererOptions& options) {
  auto r = std::unique_ptr<GuiRenderer>(new GuiRenderer(window));
  r->vsync_ = options.vsync;
  const bool validation = options.validation || std::getenv("VOLTUNE_VALIDATION") != nullptr;
  auto instance = vk::Instance::create({validation, Window::required_instance_extensions()});
  if (!instance) return instance.error();
  r->instance_ = std::move(instance).value();
  r->surface_ = window.create_surface(r->instance_.get());
  auto device = vk::Device::create(r->instance_, {vk::device_request(options.device), r->surface_});
  if (!device) return device.error();
  r->device_ = std::move(device).value();
  VkDevice dev = r->device_.get();

  r->create_swapchain();
  // The preview in the swapchain's own format: where it lands 1:1 (the usual
  // case) it is copied, not blitted, which on lavapipe is a memcpy rather
  // than a textured draw. Swizzled on the CPU once per new picture.
  r->preview_format_ = r->format_ == VK_FORMAT_B8G8R8A8_UNORM ? VK_FORMAT_B8G8R8A8_UNORM : VK_FORMAT_R8G8B8A8_UNORM;
  r->blit_supported_ = format_has(r->device_.physical(), r->preview_format_,
                                  VK_FORMAT_FEATURE_BLIT_SRC_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT) &&
                       format_has(r->device_.physical(), r->format_, VK_FORMAT_FEATURE_BLIT_DST_BIT);

  // The render pass ImGui draws in: the swapchain image arrives holding the
  // cleared background and the preview (transfers), so it is loaded.
  VkAttachmentDescription colour{};
  colour.format = r->format_;
  colour.samples = VK_SAMPLE_COUNT_1_BIT;
  colour.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
  colour.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  colour.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  colour.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  colour.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  colour.finalLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &ref;
  VkSubpassDependency deps[2]{};
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 0;
  deps[0].srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[0].srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].srcSubpass = 0;
  deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT;
  deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  VkRenderPassCreateInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  rp.attachmentCount = 1;
  rp.pAttachments = &colour;
  rp.subpassCount = 1;
  rp.pSubpasses = &subpass;
  rp.dependencyCount = 2;
  rp.pDependencies = deps;
  vk::vk_check(vkCreateRenderPass(dev, &rp, nullptr, &r->render_pass_), "vkCreateRenderPass");
  r->device_.set_name(VK_OBJECT_TYPE_RENDER_PASS, r->render_pass_, "gui.render_pass");
  r->build_views();  // views and framebuffers need the render pass

  VkDescriptorPoolSize pool_size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 4};
  VkDescriptorPoolCreateInfo pool{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pool.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  pool.maxSets = 4;
  pool.poolSizeCount = 1;
  pool.pPoolSizes = &pool_size;
  VkDescriptorPool p = VK_NULL_HANDLE;
  vk::vk_check(vkCreateDescriptorPool(dev, &pool, nullptr, &p), "vkCreateDescriptorPool");
  r->imgui_pool_ = vk::DescriptorPool(dev, p);

  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = r->device_.command_pool();
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  vk::vk_check(vkAllocateCommandBuffers(dev, &ai, &r->cmd_), "vkAllocateCommandBuffers");
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence fence = VK_NULL_HANDLE;
  vk::vk_check(vkCreateFence(dev, &fi, nullptr, &fence), "vkCreateFence");
  r->fence_ = vk::Fence(dev, fence);
  r->acquired_ = make_semaphore(dev);

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  r->imgui_context_ = true;
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the layout is the program's, not a file in the working directory
  ImGui::StyleColorsDark();
  ImGuiStyle& style = ImGui::GetStyle();
  // Windows without a background of their own show the cleared frame: make
  // both the same colour (a filled window costs lavapipe a blended quad).
  style.Colors[ImGuiCol_WindowBg] = ImVec4(kBackground[0], kBackground[1], kBackground[2], 1.0f);
  style.WindowRounding = 0.0f;
  if (!ImGui_ImplGlfw_InitForVulkan(window.handle(), true)) return make_error("Dear ImGui: GLFW backend failed");
  r->imgui_glfw_ = true;
  ImGui_ImplVulkan_InitInfo info{};
  info.Instance = r->instance_.get();
  info.PhysicalDevice = r->device_.physical();
  info.Device = dev;
  info.QueueFamily = r->device_.queue_family();
  info.Queue = r->device_.queue();
  info.DescriptorPool = r->imgui_pool_.get();
  info.Subpass = 0;
  info.MinImageCount = 2;
  info.ImageCount = static_cast<std::uint32_t>(std::max<std::size_t>(2, r->images_.size()));
  info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  info.CheckVkResultFn = imgui_check;
  if (!ImGui_ImplVulkan_Init(&info, r->render_pass_)) return make_error("Dear ImGui: Vulkan backend failed");
  r->imgui_vulkan_ = true;
  vk::submit_and_wait(r->device_, [](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
  ImGui_ImplVulkan_DestroyFontUploadObjects();
  return r;
}

GuiRenderer::~GuiRenderer() {
  if (device_.get() != VK_NULL_HANDLE) device_.wait_idle();
  if (imgui_vulkan_) ImGui_ImplVulkan_Shutdown();
  if (imgui_glfw_) ImGui_ImplGlfw_Shutdown();
  if (imgui_context_) ImGui::DestroyContext();
  if (device_.get() != VK_NULL_HANDLE) {
    destroy_swapchain_views();
    destroy_layer();
    if (swapchain_ != VK_NULL_HANDLE) vkDestroySwapchainKHR(device_.get(), swapchain_, nullptr);
    if (render_pass_ != VK_NULL_HANDLE) vkDestroyRenderPass(device_.get(), render_pass_, nullptr);
    if (cmd_ != VK_NULL_HANDLE) vkFreeCommandBuffers(device_.get(), device_.command_pool(), 1, &cmd_);
  }
  // Device-level owners go before the device, the surface before the instance.
  rendered_.clear();
  acquired_.reset();
  fence_.reset();
  imgui_pool_.reset();
  preview_ = vk::Image{};
  preview_dimmed_ = vk::Image{};
  preview_staging_ = vk::Buffer{};
  readback_ = vk::Buffer{};
  device_ = vk::Device{};
  if (surface_ != VK_NULL_HANDLE) vkDestroySurfaceKHR(instance_.get(), surface_, nullptr);
}

void GuiRenderer::create_swapchain() {
  VkPhysicalDevice physical = device_.physical();
  VkSurfaceCapabilitiesKHR caps;
  vk::vk_check(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(physical, surface_, &caps),
               "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
  if ((caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT) == 0) {
    throw vk::VulkanError("the window surface takes no transfers (clear, preview blit)", VK_ERROR_FEATURE_NOT_PRESENT);
  }
  capture_supported_ = (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT) != 0;
  std::uint32_t n = 0;
  vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface_, &n, nullptr);
  std::vector<VkSurfaceFormatKHR> formats(n);
  vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface_, &n, formats.data());
  VkSurfaceFormatKHR chosen = formats.empty() ? VkSurfaceFormatKHR{} : formats[0];
  for (const auto& f : formats) {
    // UNORM: the tiles' colours and ImGui's are display values already.
    if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) {
      chosen = f;
      break;
    }
  }
  if (format_ != VK_FORMAT_UNDEFINED && chosen.format != format_) {
    throw vk::VulkanError("the window's surface format changed", VK_ERROR_FORMAT_NOT_SUPPORTED);
  }
  format_ = chosen.format;
  const auto [fw, fh] = window_.framebuffer_size();
  extent_ = caps.currentExtent.width != UINT32_MAX
                ? caps.currentExtent
                : VkExtent2D{std::clamp(fw, caps.minImageExtent.width, caps.maxImageExtent.width),
                             std::clamp(fh, caps.minImageExtent.height, caps.maxImageExtent.height)};
  std::uint32_t modes_n = 0;
  vkGetPhysicalDeviceSurfacePresentModesKHR(physical, surface_, &modes_n, nullptr);
  std::vector<VkPresentModeKHR> modes(modes_n);
  vkGetPhysicalDeviceSurfacePresentModesKHR(physical, surface_, &modes_n, modes.data());
  present_mode_ = VK_PRESENT_MODE_FIFO_KHR;
  if (!vsync_) {
    for (auto m : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR}) {
      if (std::find(modes.begin(), modes.end(), m) != modes.end()) {
        present_mode_ = m;
        break;
      }
    }
  }
  VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  ci.surface = surface_;
  ci.minImageCount = std::max(caps.minImageCount + 1, 2u);
  if (caps.maxImageCount > 0) ci.minImageCount = std::min(ci.minImageCount, caps.maxImageCount);
  ci.imageFormat = chosen.format;
  ci.imageColorSpace = chosen.colorSpace;
  ci.imageExtent = extent_;
  ci.imageArrayLayers = 1;
  ci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                  (capture_supported_ ? static_cast<VkImageUsageFlags>(VK_IMAGE_USAGE_TRANSFER_SRC_BIT) : VkImageUsageFlags{0});
  ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ci.preTransform = caps.currentTransform;
  ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  ci.presentMode = present_mode_;
  ci.clipped = VK_TRUE;
  ci.oldSwapchain = swapchain_;
  VkSwapchainKHR created = VK_NULL_HANDLE;
  vk::vk_check(vkCreateSwapchainKHR(device_.get(), &ci, nullptr, &created), "vkCreateSwapchainKHR");
  if (swapchain_ != VK_NULL_HANDLE) vkDestroySwapchainKHR(device_.get(), swapchain_, nullptr);
  swapchain_ = created;
  device_.set_name(VK_OBJECT_TYPE_SWAPCHAIN_KHR, swapchain_, "gui.swapchain");
  std::uint32_t count = 0;
  vkGetSwapchainImagesKHR(device_.get(), swapchain_, &count, nullptr);
  images_.resize(count);
  vkGetSwapchainImagesKHR(device_.get(), swapchain_, &count, images_.data());
}

void GuiRenderer::destroy_swapchain_views() {
  for (auto fb : framebuffers_) vkDestroyFramebuffer(device_.get(), fb, nullptr);
  for (auto v : views_) vkDestroyImageView(device_.get(), v, nullptr);
  framebuffers_.clear();
  views_.clear();
}

void GuiRenderer::recreate_swapchain() {
  device_.wait_idle();
  destroy_swapchain_views();
  create_swapchain();
  build_views();
  needs_recreate_ = false;
}

void GuiRenderer::build_views() {
  VkDevice dev = device_.get();
  for (VkImage image : images_) {
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = image;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = format_;
    vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageView view = VK_NULL_HANDLE;
    vk::vk_check(vkCreateImageView(dev, &vi, nullptr, &view), "vkCreateImageView");
    views_.push_back(view);
    VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fi.renderPass = render_pass_;
    fi.attachmentCount = 1;
    fi.pAttachments = &view;
    fi.width = extent_.width;
    fi.height = extent_.height;
    fi.layers = 1;
    VkFramebuffer fb = VK_NULL_HANDLE;
    vk::vk_check(vkCreateFramebuffer(dev, &fi, nullptr, &fb), "vkCreateFramebuffer");
    framebuffers_.push_back(fb);
  }
  rendered_.clear();
  for (std::size_t i = 0; i < images_.size(); ++i) rendered_.push_back(make_semaphore(dev));
  const VkDeviceSize bytes = VkDeviceSize{extent_.width} * extent_.height * 4;
  if (capture_supported_ && readback_.size() < bytes) {
    readback_ = vk::create_buffer(device_, {bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryDomain::Readback,
                                            "gui.readback"});
  }
}

void GuiRenderer::begin_frame(bool ignore_mouse) {
  ImGui_ImplVulkan_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  if (ignore_mouse) {
    ImGuiIO& io = ImGui::GetIO();
    io.MousePos = ImVec2(-FLT_MAX, -FLT_MAX);
    for (bool& down : io.MouseDown) down = false;
    io.MouseWheel = io.MouseWheelH = 0.0f;
  }
  ImGui::NewFrame();
}

void GuiRenderer::ensure_preview_image(std::uint32_t width, std::uint32_t height) {
  if (preview_ && preview_.extent().width == width && preview_.extent().height == height) return;
  device_.wait_idle();
  vk::ImageInfo info;
  info.type = VK_IMAGE_TYPE_2D;
  info.format = preview_format_;
  info.extent = {width, height, 1};
  info.usage = VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  info.name = "gui.preview";
  preview_ = vk::create_image(device_, info);
  info.name = "gui.preview_dimmed";
  preview_dimmed_ = vk::create_image(device_, info);
  preview_layout_ = VK_IMAGE_LAYOUT_UNDEFINED;
  // Both pictures in one staging buffer: the preview, then its dimmed copy.
  const VkDeviceSize bytes = VkDeviceSize{width} * height * 4 * 2;
  if (preview_staging_.size() < bytes) {
    preview_staging_ = vk::create_buffer(device_, {bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, vk::MemoryDomain::Upload,
                                                   "gui.preview_staging"});
  }
}

void GuiRenderer::set_preview(const ImageRGBA8& image, bool changed, ScreenRect dest, ScreenRect dim, float dim_alpha) {
  preview_dest_ = dest;
  dim_rect_ = dim;
  if (!blit_supported_ || image.width == 0 || image.height == 0) return;
  dim_alpha = std::clamp(dim_alpha, 0.0f, 1.0f);
  const bool resized = !preview_ || preview_.extent().width != image.width || preview_.extent().height != image.height;
  if (!changed && !resized && dim_alpha == dim_alpha_) return;
  dim_alpha_ = dim_alpha;
  ensure_preview_image(image.width, image.height);
  // The previous frame finished (render() waits), so the staging buffer is free.
  auto* out = preview_staging_.mapped_as<std::uint8_t>();
  std::memcpy(out, image.pixels.data(), image.pixels.size());
  const bool bgra = preview_format_ == VK_FORMAT_B8G8R8A8_UNORM;
  if (bgra) {
    for (std::size_t i = 0; i < image.pixels.size(); i += 4) std::swap(out[i], out[i + 2]);
  }
  // The dimmed copy: the picture seen through a window background of alpha dim_alpha.
  std::uint8_t* dimmed = out + image.pixels.size();
  // Fixed point, 8 fractional bits: this runs for every new picture.
  const auto keep = static_cast<std::uint32_t>(std::lround((1.0f - dim_alpha) * 256.0f));
  std::uint32_t add[3];
  for (std::size_t c = 0; c < 3; ++c) {
    const float bg = kBackground[bgra ? 2 - c : c];
    add[c] = static_cast<std::uint32_t>(std::lround(bg * 255.0f * dim_alpha * 256.0f)) + 128u;
  }
  const std::uint8_t* src = out;  // already in the image's channel order
  for (std::size_t i = 0; i < image.pixels.size(); i += 4) {
    dimmed[i] = static_cast<std::uint8_t>((src[i] * keep + add[0]) >> 8);
    dimmed[i + 1] = static_cast<std::uint8_t>((src[i + 1] * keep + add[1]) >> 8);
    dimmed[i + 2] = static_cast<std::uint8_t>((src[i + 2] * keep + add[2]) >> 8);
    dimmed[i + 3] = 255;
  }
  preview_staging_.flush();
  preview_upload_ = true;
}

void GuiRenderer::blit_part(VkCommandBuffer cmd, VkImage source, ScreenRect part, VkImage target) const {
  // `part` (window coordinates) inside the preview's destination: the
  // matching pixels of the picture go there.
  const ImVec2 scale = ImGui::GetIO().DisplayFramebufferScale;
  const ScreenRect& d = preview_dest_;
  const float px0 = std::max(part.x, d.x), py0 = std::max(part.y, d.y);
  const float px1 = std::min(part.x + part.w, d.x + d.w), py1 = std::min(part.y + part.h, d.y + d.h);
  if (px1 <= px0 || py1 <= py0 || d.w <= 0.0f || d.h <= 0.0f) return;
  const auto clampi = [](float v, std::uint32_t hi) {
    return static_cast<std::int32_t>(std::clamp(std::lround(v), 0l, static_cast<long>(hi)));
  };
  const std::int32_t x0 = clampi(px0 * scale.x, extent_.width), y0 = clampi(py0 * scale.y, extent_.height);
  const std::int32_t x1 = clampi(px1 * scale.x, extent_.width), y1 = clampi(py1 * scale.y, extent_.height);
  if (x1 <= x0 || y1 <= y0) return;
  const VkExtent3D src = preview_.extent();
  const float fx = static_cast<float>(src.width) / (d.w * scale.x);
  const float fy = static_cast<float>(src.height) / (d.h * scale.y);
  const auto sx = [&](std::int32_t x) { return clampi((static_cast<float>(x) - d.x * scale.x) * fx, src.width); };
  const auto sy = [&](std::int32_t y) { return clampi((static_cast<float>(y) - d.y * scale.y) * fy, src.height); };
  VkImageBlit blit{};
  blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  blit.srcOffsets[0] = {sx(x0), sy(y0), 0};
  blit.srcOffsets[1] = {sx(x1), sy(y1), 1};
  blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  blit.dstOffsets[0] = {x0, y0, 0};
  blit.dstOffsets[1] = {x1, y1, 1};
  if (blit.srcOffsets[1].x <= blit.srcOffsets[0].x || blit.srcOffsets[1].y <= blit.srcOffsets[0].y) return;
  const bool one_to_one = blit.srcOffsets[1].x - blit.srcOffsets[0].x == x1 - x0 &&
                          blit.srcOffsets[1].y - blit.srcOffsets[0].y == y1 - y0;
  if (one_to_one && preview_format_ == format_) {
    VkImageCopy copy{};
    copy.srcSubresource = blit.srcSubresource;
    copy.srcOffset = blit.srcOffsets[0];
    copy.dstSubresource = blit.dstSubresource;
    copy.dstOffset = blit.dstOffsets[0];
    copy.extent = {static_cast<std::uint32_t>(x1 - x0), static_cast<std::uint32_t>(y1 - y0), 1};
    vkCmdCopyImage(cmd, source, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                   &copy);
    return;
  }
  vkCmdBlitImage(cmd, source, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                 &blit, VK_FILTER_LINEAR);
}

void GuiRenderer::record_preview(VkCommandBuffer cmd, VkImage target) {
  if (!preview_) return;
  if (preview_upload_) {
    const VkDeviceSize bytes = VkDeviceSize{preview_.extent().width} * preview_.extent().height * 4;
    VkDeviceSize offset = 0;
    for (VkImage image : {preview_.get(), preview_dimmed_.get()}) {
      image_barrier(cmd, image, preview_layout_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT,
                    VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
      VkBufferImageCopy copy{};
      copy.bufferOffset = offset;
      copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      copy.imageExtent = preview_.extent();
      vkCmdCopyBufferToImage(cmd, preview_staging_.get(), image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
      image_barrier(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                    VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                    VK_ACCESS_TRANSFER_READ_BIT);
      offset += bytes;
    }
    preview_layout_ = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    preview_upload_ = false;
    ++preview_serial_;
  }
  if (preview_layout_ != VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL) return;
  blit_part(cmd, preview_.get(), preview_dest_, target);
  if (dim_rect_.w > 0.0f && dim_rect_.h > 0.0f) {
    // The dimmed copy lands where it overlaps the first: order the two writes.
    image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                  VK_ACCESS_TRANSFER_WRITE_BIT);
    blit_part(cmd, preview_dimmed_.get(), dim_rect_, target);
  }
}

void GuiRenderer::set_layer(const ImDrawList* list, std::uint64_t key, ScreenRect rect) {
  layer_list_ = capture_supported_ ? list : nullptr;
  layer_key_ = key;
  layer_rect_ = rect;
}

void GuiRenderer::destroy_layer() {
  if (layer_framebuffer_ != VK_NULL_HANDLE) vkDestroyFramebuffer(device_.get(), layer_framebuffer_, nullptr);
  layer_framebuffer_ = VK_NULL_HANDLE;
  layer_image_ = vk::Image{};
  layer_layout_ = VK_IMAGE_LAYOUT_UNDEFINED;
  layer_drawn_key_ = 0;
}

void GuiRenderer::record_layer(VkCommandBuffer cmd, VkImage target) {
  if (layer_list_ == nullptr) return;
  const ImVec2 scale = ImGui::GetIO().DisplayFramebufferScale;
  const auto clampi = [](float v, std::uint32_t hi) {
    return static_cast<std::int32_t>(std::clamp(std::lround(v), 0l, static_cast<long>(hi)));
  };
  const std::int32_t x0 = clampi(layer_rect_.x * scale.x, extent_.width);
  const std::int32_t y0 = clampi(layer_rect_.y * scale.y, extent_.height);
  const std::int32_t x1 = clampi((layer_rect_.x + layer_rect_.w) * scale.x, extent_.width);
  const std::int32_t y1 = clampi((layer_rect_.y + layer_rect_.h) * scale.y, extent_.height);
  if (x1 <= x0 || y1 <= y0) return;
  const auto w = static_cast<std::uint32_t>(x1 - x0), h = static_cast<std::uint32_t>(y1 - y0);
  if (!layer_image_ || layer_image_.extent().width != w || layer_image_.extent().height != h) {
    device_.wait_idle();
    destroy_layer();
    vk::ImageInfo info;
    info.type = VK_IMAGE_TYPE_2D;
    info.format = format_;
    info.extent = {w, h, 1};
    info.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    info.name = "gui.layer";
    layer_image_ = vk::create_image(device_, info);
    VkImageView view = layer_image_.view();
    VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fi.renderPass = render_pass_;  // compatible: same format, one sample
    fi.attachmentCount = 1;
    fi.pAttachments = &view;
    fi.width = w;
    fi.height = h;
    fi.layers = 1;
    vk::vk_check(vkCreateFramebuffer(device_.get(), &fi, nullptr, &layer_framebuffer_), "vkCreateFramebuffer");
  }
  // What the picture must show: the list, where it is, and what lies under it.
  std::uint64_t key = layer_key_;
  for (std::uint64_t v : {static_cast<std::uint64_t>(x0), static_cast<std::uint64_t>(y0), preview_serial_,
                          static_cast<std::uint64_t>(std::lround(dim_alpha_ * 1000.0f)),
                          static_cast<std::uint64_t>(std::lround(dim_rect_.x)),
                          static_cast<std::uint64_t>(std::lround(dim_rect_.y)),
                          static_cast<std::uint64_t>(std::lround(dim_rect_.w)),
                          static_cast<std::uint64_t>(std::lround(dim_rect_.h)),
                          static_cast<std::uint64_t>(std::lround(preview_dest_.x)),
                          static_cast<std::uint64_t>(std::lround(preview_dest_.w))}) {
    key = (key ^ v) * 1099511628211ull;
  }
  if (key == 0) key = 1;
  const VkImageSubresourceLayers layers{VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  if (key != layer_drawn_key_) {
    // The frame under the layer becomes its background ...
    image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                  VK_ACCESS_TRANSFER_READ_BIT);
    image_barrier(cmd, layer_image_.get(), layer_layout_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                  VK_ACCESS_TRANSFER_WRITE_BIT);
    VkImageCopy in{};
    in.srcSubresource = layers;
    in.srcOffset = {x0, y0, 0};
    in.dstSubresource = layers;
    in.extent = {w, h, 1};
    vkCmdCopyImage(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, layer_image_.get(),
                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &in);
    image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                  VK_ACCESS_TRANSFER_WRITE_BIT);
    image_barrier(cmd, layer_image_.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                  VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
    // ... and the list is drawn over it, with the layer's origin at (x0, y0).
    ImDrawList* lists[1] = {const_cast<ImDrawList*>(layer_list_)};
    ImDrawData data;
    data.Valid = true;
    data.CmdListsCount = 1;
    data.CmdLists = lists;
    data.TotalVtxCount = layer_list_->VtxBuffer.Size;
    data.TotalIdxCount = layer_list_->IdxBuffer.Size;
    data.DisplayPos = ImVec2(static_cast<float>(x0) / scale.x, static_cast<float>(y0) / scale.y);
    data.DisplaySize = ImVec2(static_cast<float>(w) / scale.x, static_cast<float>(h) / scale.y);
    data.FramebufferScale = scale;
    VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rp.renderPass = render_pass_;
    rp.framebuffer = layer_framebuffer_;
    rp.renderArea = {{0, 0}, {w, h}};
    vkCmdBeginRenderPass(cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
    ImGui_ImplVulkan_RenderDrawData(&data, cmd);
    vkCmdEndRenderPass(cmd);
    image_barrier(cmd, layer_image_.get(), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                  VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    layer_layout_ = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    layer_drawn_key_ = key;
    ++layer_renders_;
  }
  // After the preview's writes to the same pixels.
  image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                VK_ACCESS_TRANSFER_WRITE_BIT);
  VkImageCopy out{};
  out.srcSubresource = layers;
  out.dstSubresource = layers;
  out.dstOffset = {x0, y0, 0};
  out.extent = {w, h, 1};
  vkCmdCopyImage(cmd, layer_image_.get(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target,
                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &out);
}

bool GuiRenderer::render(ImageRGBA8* capture) {
  ImDrawData* draw_data = ImGui::GetDrawData();
  const auto [fw, fh] = window_.framebuffer_size();
  if (fw == 0 || fh == 0 || draw_data == nullptr) return false;
  if (needs_recreate_ || fw != extent_.width || fh != extent_.height) {
    needs_recreate_ = true;
    recreate_swapchain();
    return false;
  }
  std::uint32_t index = 0;
  const VkResult acquired =
      vkAcquireNextImageKHR(device_.get(), swapchain_, UINT64_MAX, acquired_.get(), VK_NULL_HANDLE, &index);
  if (acquired == VK_ERROR_OUT_OF_DATE_KHR) {
    needs_recreate_ = true;
    recreate_swapchain();
    return false;
  }
  if (acquired != VK_SUBOPTIMAL_KHR) vk::vk_check(acquired, "vkAcquireNextImageKHR");
  const bool want_capture = capture != nullptr && capture_supported_;

  VkCommandBuffer cmd = cmd_;
  vk::vk_check(vkResetCommandBuffer(cmd, 0), "vkResetCommandBuffer");
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vk::vk_check(vkBeginCommandBuffer(cmd, &bi), "vkBeginCommandBuffer");
  VkImage target = images_[index];
  image_barrier(cmd, target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                VK_PIPELINE_STAGE_TRANSFER_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
  const VkClearColorValue background{{kBackground[0], kBackground[1], kBackground[2], 1.0f}};
  const VkImageSubresourceRange all{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdClearColorImage(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &background, 1, &all);
  // Clear and blit write the same image: order them.
  image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                VK_ACCESS_TRANSFER_WRITE_BIT);
  record_preview(cmd, target);
  record_layer(cmd, target);
  image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);

  VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  rp.renderPass = render_pass_;
  rp.framebuffer = framebuffers_[index];
  rp.renderArea = {{0, 0}, extent_};
  vkCmdBeginRenderPass(cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
  ImGui_ImplVulkan_RenderDrawData(draw_data, cmd);
  vkCmdEndRenderPass(cmd);

  if (want_capture) {
    image_barrier(cmd, target, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                  VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {extent_.width, extent_.height, 1};
    vkCmdCopyImageToBuffer(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_.get(), 1, &copy);
    VkBufferMemoryBarrier host{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
    host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    host.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    host.buffer = readback_.get();
    host.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1, &host, 0,
                         nullptr);
    image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                  VK_PIPELINE_STAGE_TRANSFER_BIT, 0, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0);
  } else {
    image_barrier(cmd, target, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                  VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                  VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0);
  }
  vk::vk_check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");

  const VkSemaphore wait = acquired_.get();
  const VkSemaphore signal = rendered_[index].get();
  const VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_TRANSFER_BIT;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.waitSemaphoreCount = 1;
  si.pWaitSemaphores = &wait;
  si.pWaitDstStageMask = &wait_stage;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  si.signalSemaphoreCount = 1;
  si.pSignalSemaphores = &signal;
  const VkFence fence = fence_.get();
  vk::vk_check(vkResetFences(device_.get(), 1, &fence), "vkResetFences");
  vk::vk_check(vkQueueSubmit(device_.queue(), 1, &si, fence), "vkQueueSubmit");

  VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  pi.waitSemaphoreCount = 1;
  pi.pWaitSemaphores = &signal;
  pi.swapchainCount = 1;
  pi.pSwapchains = &swapchain_;
  pi.pImageIndices = &index;
  const VkResult presented = vkQueuePresentKHR(device_.queue(), &pi);
  vk::vk_check(vkWaitForFences(device_.get(), 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  if (presented == VK_ERROR_OUT_OF_DATE_KHR || presented == VK_SUBOPTIMAL_KHR || acquired == VK_SUBOPTIMAL_KHR) {
    needs_recreate_ = true;
  } else {
    vk::vk_check(presented, "vkQueuePresentKHR");
  }

  if (want_capture) {
    readback_.invalidate();
    *capture = ImageRGBA8(extent_.width, extent_.height);
    const auto* src = readback_.mapped_as<const std::uint8_t>();
    std::memcpy(capture->pixels.data(), src, capture->pixels.size());
    if (format_ == VK_FORMAT_B8G8R8A8_UNORM) {
      for (std::size_t i = 0; i < capture->pixels.size(); i += 4) std::swap(capture->pixels[i], capture->pixels[i + 2]);
    }
    for (std::size_t i = 3; i < capture->pixels.size(); i += 4) capture->pixels[i] = 255;
  }
  return true;
}

}  // namespace voltune::gui
