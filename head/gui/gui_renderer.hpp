#pragma once
// The GUI's Vulkan side, on the shared core (common/gpu): instance
// (validation optional), window surface, device, swapchain, one render pass
// in which Dear ImGui draws, the wall
// preview (uploaded when it changed, blitted behind the UI: ImGui 1.86's
// Vulkan backend binds only its font texture, so the picture is not an
// ImGui texture but part of the frame under the widgets) and read-back of a
// finished frame for screenshots and plot exports.
//
// One frame in flight: render() submits and waits, which on a CPU device
// (lavapipe) costs nothing extra and keeps resource reuse trivial.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "common/image.hpp"
#include "common/result.hpp"
#include "common/gpu/buffer.hpp"
#include "common/gpu/commands.hpp"
#include "common/gpu/device.hpp"
#include "common/gpu/handle.hpp"
#include "common/gpu/image.hpp"
#include "common/gpu/instance.hpp"
#include "common/gpu/swapchain.hpp"
#include "common/gpu/window.hpp"

struct ImDrawList;

namespace voltune::gui {

// The colour of the cleared frame and of every window background.
inline constexpr float kWindowBackground[3] = {0.06f, 0.06f, 0.065f};

struct RendererOptions {
  bool validation = false;            // also on with VOLTUNE_VALIDATION=1
  std::optional<std::string> device;  // --device / VOLTUNE_DEVICE
  bool vsync = true;                  // FIFO; off: immediate or mailbox when offered
};

// A rectangle in window coordinates (ImGui's).
struct ScreenRect {
  float x = 0.0f, y = 0.0f, w = 0.0f, h = 0.0f;
  bool contains(float px, float py) const { return px >= x && py >= y && px < x + w && py < y + h; }
};

class GuiRenderer {
 public:
  // Creates the Vulkan objects and the ImGui context with its GLFW and
  // Vulkan backends (installing GLFW callbacks on `window`).
  static Result<std::unique_ptr<GuiRenderer>> create(Window& window, const RendererOptions& options);
  ~GuiRenderer();
  GuiRenderer(const GuiRenderer&) = delete;
  GuiRenderer& operator=(const GuiRenderer&) = delete;

  // Starts an ImGui frame (both backends, then ImGui::NewFrame()). With
  // `ignore_mouse` the pointer is taken as outside the window (scripted runs:
  // no hover effects from wherever the pointer happens to be).
  void begin_frame(bool ignore_mouse = false);
  // The preview drawn behind the UI this frame into `dest`; the image is
  // uploaded again only when `changed` (or its size or dim_alpha changed).
  // Where it lies under `dim` (a window without a background of its own, the
  // plot) the picture is shown dimmed by dim_alpha, as if seen through a
  // translucent window background: a second blit of a pre-dimmed copy, much
  // cheaper on lavapipe than ImGui blending a window-sized quad.
  void set_preview(const ImageRGBA8& image, bool changed, ScreenRect dest, ScreenRect dim = {}, float dim_alpha = 0.0f);
  void clear_preview() { preview_dest_ = {}; }
  // A layer: a draw list kept as a picture, redrawn only when `key` changes
  // (or what lies under it), copied into the frame at `rect` before the UI.
  // ImGui 1.86 has no render-to-texture, so the renderer does it: the frame
  // under `rect` (cleared frame, preview) is copied into the layer image, the
  // list drawn over it with ImGui's own pipeline, and the result copied back
  // every frame. Call every frame it should show; nullptr: no layer.
  void set_layer(const ImDrawList* list, std::uint64_t key, ScreenRect rect);
  bool layers_supported() const { return capture_supported_; }
  std::uint64_t layer_renders() const { return layer_renders_; }
  // Renders ImGui's draw data (after ImGui::Render()) and presents it. With
  // `capture`, the frame is read back too (RGBA8, framebuffer size). Returns
  // false when the frame was skipped (window minimised, swapchain rebuilt).
  bool render(ImageRGBA8* capture = nullptr);

  bool can_capture() const { return capture_supported_; }
  std::uint64_t validation_messages() const { return instance_.validation_messages(); }
  std::string last_validation_message() const { return instance_.last_validation_message(); }
  bool validation_enabled() const { return instance_.validation_enabled(); }
  const std::string& device_name() const { return device_.info().name; }
  VkExtent2D extent() const { return swapchain_.extent(); }
  VkPresentModeKHR present_mode() const { return swapchain_.present_mode(); }

 private:
  GuiRenderer(Window& window) : window_(window) {}
  void create_swapchain();
  void recreate_swapchain();
  void build_framebuffers();
  void ensure_preview_image(std::uint32_t width, std::uint32_t height);
  void record_preview(VkCommandBuffer cmd, VkImage target);
  void blit_part(VkCommandBuffer cmd, VkImage source, ScreenRect part, VkImage target) const;
  void record_layer(VkCommandBuffer cmd, VkImage target);
  void destroy_layer();

  // Owners only, declared in creation order: they are destroyed in reverse
  // (device-level objects, the device, the surface, the instance).
  Window& window_;
  bool vsync_ = true;
  vk::Instance instance_;
  vk::Surface surface_;
  vk::Device device_;
  vk::Swapchain swapchain_;  // its images' views are its own
  VkFormat preview_format_ = VK_FORMAT_R8G8B8A8_UNORM;
  bool capture_supported_ = false;
  bool blit_supported_ = false;
  bool needs_recreate_ = false;
  vk::RenderPass render_pass_;
  std::vector<vk::Framebuffer> framebuffers_;  // one per swapchain image
  std::vector<vk::Semaphore> rendered_;        // one per swapchain image
  vk::DescriptorPool imgui_pool_;
  vk::CommandContext commands_;
  vk::Semaphore acquired_;

  vk::Image preview_, preview_dimmed_;
  ScreenRect dim_rect_;
  float dim_alpha_ = -1.0f;
  VkImageLayout preview_layout_ = VK_IMAGE_LAYOUT_UNDEFINED;
  vk::Buffer preview_staging_;
  bool preview_upload_ = false;
  ScreenRect preview_dest_;
  vk::Buffer readback_;
  std::uint64_t preview_serial_ = 0;  // +1 per upload: what a layer lies over changed

  // The layer (set_layer).
  const ImDrawList* layer_list_ = nullptr;
  std::uint64_t layer_key_ = 0;
  ScreenRect layer_rect_;
  vk::Image layer_image_;
  vk::Framebuffer layer_framebuffer_;
  VkImageLayout layer_layout_ = VK_IMAGE_LAYOUT_UNDEFINED;
  std::uint64_t layer_drawn_key_ = 0;  // what the picture shows now (0: nothing)
  std::uint64_t layer_renders_ = 0;

  bool imgui_context_ = false, imgui_glfw_ = false, imgui_vulkan_ = false;
};

}  // namespace voltune::gui
