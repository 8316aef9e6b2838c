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
#include "common/gpu/device_selection.hpp"
#include "common/gpu/render_pass.hpp"

namespace voltune::gui {

namespace {

void imgui_check(VkResult r) {
  if (r < 0) throw vk::VulkanError("Dear ImGui's Vulkan backend", r);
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
  r->surface_ = vk::Surface(r->instance_.get(), window.create_surface(r->instance_.get()));
  auto device = vk::Device::create(r->instance_, {vk::device_request(options.device), r->surface_.get()});
  if (!device) return device.error();
  r->device_ = std::move(device).value();
  VkDevice dev = r->device_.get();

  r->create_swapchain();
  const VkFormat format = r->swapchain_.format();
  // The preview in the swapchain's own format: where it lands 1:1 (the usual
  // case) it is copied, not blitted, which on lavapipe is a memcpy rather
  // than a textured draw. Swizzled on the CPU once per new picture.
  r->preview_format_ = format == VK_FORMAT_B8G8R8A8_UNORM ? VK_FORMAT_B8G8R8A8_UNORM : VK_FORMAT_R8G8B8A8_UNORM;
  r->blit_supported_ = format_has(r->device_.physical(), r->preview_format_,
                                  VK_FORMAT_FEATURE_BLIT_SRC_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT) &&
                       format_has(r->device_.physical(), format, VK_FORMAT_FEATURE_BLIT_DST_BIT);

  // The render pass ImGui draws in: the swapchain image arrives holding the
  // cleared background and the preview (transfers), so it is loaded.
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
  r->render_pass_ = vk::create_colour_pass(
      r->device_, {format, VK_ATTACHMENT_LOAD_OP_LOAD, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                   VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, deps, "gui.render_pass"});
  r->build_framebuffers();  // framebuffers need the render pass

  VkDescriptorPoolSize pool_size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 4};
  VkDescriptorPoolCreateInfo pool{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pool.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  pool.maxSets = 4;
  pool.poolSizeCount = 1;
  pool.pPoolSizes = &pool_size;
  VkDescriptorPool p = VK_NULL_HANDLE;
  vk::vk_check(vkCreateDescriptorPool(dev, &pool, nullptr, &p), "vkCreateDescriptorPool");
  r->imgui_pool_ = vk::DescriptorPool(dev, p);
  r->device_.set_name(VK_OBJECT_TYPE_DESCRIPTOR_POOL, p, "gui.imgui_pool");

  r->commands_ = vk::CommandContext(r->device_, "gui.commands");
  r->acquired_ = vk::create_semaphore(r->device_, "gui.acquired");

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
  info.ImageCount = static_cast<std::uint32_t>(std::max<std::size_t>(2, r->swapchain_.image_count()));
  info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  info.CheckVkResultFn = imgui_check;
  if (!ImGui_ImplVulkan_Init(&info, r->render_pass_.get())) return make_error("Dear ImGui: Vulkan backend failed");
  r->imgui_vulkan_ = true;
  vk::submit_and_wait(r->device_, [](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
  ImGui_ImplVulkan_DestroyFontUploadObjects();
  return r;
}

GuiRenderer::~GuiRenderer() {
  if (device_.get() != VK_NULL_HANDLE) device_.wait_idle();
  // ImGui's Vulkan objects go while the device and its descriptor pool live;
  // the members' owners then go in reverse order of creation.
  if (imgui_vulkan_) ImGui_ImplVulkan_Shutdown();
  if (imgui_glfw_) ImGui_ImplGlfw_Shutdown();
  if (imgui_context_) ImGui::DestroyContext();
}

void GuiRenderer::create_swapchain() {
  const auto [fw, fh] = window_.framebuffer_size();
  vk::SwapchainInfo info;
  info.wanted = {fw, fh};
  info.vsync = vsync_;
  info.unsynced_modes = {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR};
  // Cleared, blitted into (the preview), drawn in (ImGui); read back for
  // screenshots and layers where the surface allows it.
  info.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  info.optional_usage = VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  info.extra_images = 1;
  info.name = "gui.swapchain";
  vk::Swapchain next(device_, surface_.get(), info, swapchain_.get());
  if (swapchain_.get() != VK_NULL_HANDLE && next.format() != swapchain_.format()) {
    throw vk::VulkanError("the window's surface format changed", VK_ERROR_FORMAT_NOT_SUPPORTED);
  }
  swapchain_ = std::move(next);
  capture_supported_ = (swapchain_.usage() & VK_IMAGE_USAGE_TRANSFER_SRC_BIT) != 0;
}

void GuiRenderer::recreate_swapchain() {
  device_.wait_idle();
  framebuffers_.clear();
  create_swapchain();
  build_framebuffers();
  needs_recreate_ = false;
}

void GuiRenderer::build_framebuffers() {
  framebuffers_.clear();
  rendered_.clear();
  const VkExtent2D extent = swapchain_.extent();
  for (std::uint32_t i = 0; i < swapchain_.image_count(); ++i) {
    const std::string n = std::to_string(i);
    framebuffers_.push_back(
        vk::create_framebuffer(device_, render_pass_.get(), swapchain_.view(i), extent, "gui.framebuffer[" + n + "]"));
    rendered_.push_back(vk::create_semaphore(device_, "gui.rendered[" + n + "]"));
  }
  const VkDeviceSize bytes = VkDeviceSize{extent.width} * extent.height * 4;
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
  const VkExtent2D extent = swapchain_.extent();
  const float px0 = std::max(part.x, d.x), py0 = std::max(part.y, d.y);
  const float px1 = std::min(part.x + part.w, d.x + d.w), py1 = std::min(part.y + part.h, d.y + d.h);
  if (px1 <= px0 || py1 <= py0 || d.w <= 0.0f || d.h <= 0.0f) return;
  const auto clampi = [](float v, std::uint32_t hi) {
    return static_cast<std::int32_t>(std::clamp(std::lround(v), 0l, static_cast<long>(hi)));
  };
  const std::int32_t x0 = clampi(px0 * scale.x, extent.width), y0 = clampi(py0 * scale.y, extent.height);
  const std::int32_t x1 = clampi(px1 * scale.x, extent.width), y1 = clampi(py1 * scale.y, extent.height);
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
  if (one_to_one && preview_format_ == swapchain_.format()) {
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
      vk::image_barrier(cmd, image, preview_layout_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                        VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                        VK_ACCESS_TRANSFER_WRITE_BIT);
      VkBufferImageCopy copy{};
      copy.bufferOffset = offset;
      copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      copy.imageExtent = preview_.extent();
      vkCmdCopyBufferToImage(cmd, preview_staging_.get(), image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
      vk::image_barrier(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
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
    vk::image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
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
  layer_framebuffer_ = vk::Framebuffer{};  // before the image its view belongs to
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
  const VkExtent2D extent = swapchain_.extent();
  const std::int32_t x0 = clampi(layer_rect_.x * scale.x, extent.width);
  const std::int32_t y0 = clampi(layer_rect_.y * scale.y, extent.height);
  const std::int32_t x1 = clampi((layer_rect_.x + layer_rect_.w) * scale.x, extent.width);
  const std::int32_t y1 = clampi((layer_rect_.y + layer_rect_.h) * scale.y, extent.height);
  if (x1 <= x0 || y1 <= y0) return;
  const auto w = static_cast<std::uint32_t>(x1 - x0), h = static_cast<std::uint32_t>(y1 - y0);
  if (!layer_image_ || layer_image_.extent().width != w || layer_image_.extent().height != h) {
    device_.wait_idle();
    destroy_layer();
    vk::ImageInfo info;
    info.type = VK_IMAGE_TYPE_2D;
    info.format = swapchain_.format();
    info.extent = {w, h, 1};
    info.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    info.name = "gui.layer";
    layer_image_ = vk::create_image(device_, info);
    // Compatible with the frame's render pass: same format, one sample.
    layer_framebuffer_ = vk::create_framebuffer(device_, render_pass_.get(), layer_image_.view(), {w, h},
                                                "gui.layer.framebuffer");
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
    vk::image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                      VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                      VK_ACCESS_TRANSFER_READ_BIT);
    vk::image_barrier(cmd, layer_image_.get(), layer_layout_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                      VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                      VK_ACCESS_TRANSFER_WRITE_BIT);
    VkImageCopy in{};
    in.srcSubresource = layers;
    in.srcOffset = {x0, y0, 0};
    in.dstSubresource = layers;
    in.extent = {w, h, 1};
    vkCmdCopyImage(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, layer_image_.get(),
                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &in);
    vk::image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                      VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                      VK_ACCESS_TRANSFER_WRITE_BIT);
    vk::image_barrier(cmd, layer_image_.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                      VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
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
    rp.renderPass = render_pass_.get();
    rp.framebuffer = layer_framebuffer_.get();
    rp.renderArea = {{0, 0}, {w, h}};
    vkCmdBeginRenderPass(cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
    ImGui_ImplVulkan_RenderDrawData(&data, cmd);
    vkCmdEndRenderPass(cmd);
    vk::image_barrier(cmd, layer_image_.get(), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                      VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                      VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    layer_layout_ = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    layer_drawn_key_ = key;
    ++layer_renders_;
  }
  // After the preview's writes to the same pixels.
  vk::image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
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
  const VkExtent2D extent = swapchain_.extent();
  if (needs_recreate_ || fw != extent.width || fh != extent.height) {
    needs_recreate_ = true;
    recreate_swapchain();
    return false;
  }
  bool suboptimal = false;
  const std::optional<std::uint32_t> acquired = swapchain_.acquire(acquired_.get(), &suboptimal);
  if (!acquired) {
    needs_recreate_ = true;
    recreate_swapchain();
    return false;
  }
  const std::uint32_t index = *acquired;
  const bool want_capture = capture != nullptr && capture_supported_;

  VkCommandBuffer cmd = commands_.begin();
  VkImage target = swapchain_.image(index);
  vk::image_barrier(cmd, target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                    VK_PIPELINE_STAGE_TRANSFER_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
  const VkClearColorValue background{{kBackground[0], kBackground[1], kBackground[2], 1.0f}};
  const VkImageSubresourceRange all{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdClearColorImage(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &background, 1, &all);
  // Clear and blit write the same image: order them.
  vk::image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                    VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                    VK_ACCESS_TRANSFER_WRITE_BIT);
  record_preview(cmd, target);
  record_layer(cmd, target);
  vk::image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                    VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                    VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                    VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);

  VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  rp.renderPass = render_pass_.get();
  rp.framebuffer = framebuffers_[index].get();
  rp.renderArea = {{0, 0}, extent};
  vkCmdBeginRenderPass(cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
  ImGui_ImplVulkan_RenderDrawData(draw_data, cmd);
  vkCmdEndRenderPass(cmd);

  if (want_capture) {
    vk::image_barrier(cmd, target, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                      VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                      VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {extent.width, extent.height, 1};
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
    vk::image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                      VK_PIPELINE_STAGE_TRANSFER_BIT, 0, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0);
  } else {
    vk::image_barrier(cmd, target, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                      VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                      VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0);
  }
  // Presented before the wait, as soon as the GPU signals `rendered`.
  const VkSemaphore rendered = rendered_[index].get();
  commands_.submit(acquired_.get(), VK_PIPELINE_STAGE_TRANSFER_BIT, rendered);
  const bool presented = swapchain_.present(device_.queue(), index, rendered);
  commands_.wait();
  if (!presented || suboptimal) needs_recreate_ = true;

  if (want_capture) {
    readback_.invalidate();
    *capture = ImageRGBA8(extent.width, extent.height);
    const auto* src = readback_.mapped_as<const std::uint8_t>();
    std::memcpy(capture->pixels.data(), src, capture->pixels.size());
    if (swapchain_.format() == VK_FORMAT_B8G8R8A8_UNORM) {
      for (std::size_t i = 0; i < capture->pixels.size(); i += 4) std::swap(capture->pixels[i], capture->pixels[i + 2]);
    }
    for (std::size_t i = 3; i < capture->pixels.size(); i += 4) capture->pixels[i] = 255;
  }
  return true;
}

}  // namespace voltune::gui
