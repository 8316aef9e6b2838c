#pragma once
// The ray caster of one display node: holds the volume and transfer function
// on the GPU and renders one tile of the wall per call. Independent of the
// daemon loop, so the render command and the tests drive it directly.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec4.hpp>

#include "common/camera.hpp"
#include "common/image.hpp"
#include "common/metric_record.hpp"
#include "common/render_params.hpp"
#include "common/result.hpp"
#include "common/preintegration.hpp"
#include "common/refinement.hpp"
#include "common/transfer_function.hpp"
#include "common/wall_config.hpp"
#include "common/volume.hpp"
#include "display/raycast_interface.hpp"
#include "display/gpu_clock.hpp"
#include "display/occupancy_grid.hpp"
#include "display/shader_variant.hpp"
#include "display/util_sampler.hpp"
#include "common/gpu/buffer.hpp"
#include "common/gpu/commands.hpp"
#include "common/gpu/compute_program.hpp"
#include "common/gpu/device.hpp"
#include "common/gpu/image.hpp"
#include "common/gpu/timestamps.hpp"

namespace voltune {

struct FrameTimings {
  std::optional<double> time_ms;     // ray-casting kernel (GPU timestamps); empty without timestamps
  std::optional<double> upscale_ms;  // upscale pass
  double frame_ms = 0.0;             // whole call on the host: uniforms, submit, wait, readback
  FrameBreakdown breakdown;          // upload, gpu, readback parts of frame_ms
  std::int64_t start_ns = 0;         // CLOCK_MONOTONIC at the start of the call
  std::int64_t end_ns = 0;           // ... and at its end
  std::optional<std::int64_t> gpu_start_ns;  // the kernel on CLOCK_MONOTONIC (calibrated timestamps)
  std::optional<std::int64_t> gpu_end_ns;
  std::uint64_t gpu_begin_ticks = 0; // raw timestamps of the ray-casting kernel
  std::uint64_t gpu_end_ticks = 0;
};

struct FrameResult {
  ImageRGBA8 image;                   // the tile, tile.width x tile.height, without edge blending
  std::optional<GpuCounters> counters;  // present when the variant has counters
  FrameTimings timings;
  UtilReading util;                   // device utilisation while the GPU worked
  VariantChoice variant;
  LowResGrid grid;
};

struct RenderOptions {
  bool counters = true;      // compile the counters in (costs a little)
  bool balance_rows = true;  // permute workgroup rows on CPU devices (see docs/raycaster.md)
  // Search and composite in separate loops (same samples, same image). Off:
  // measured slower on llvmpipe (lanes idle in each phase) and it meets the
  // driver's loop limit sooner; kept to measure that (docs/performance.md).
  bool split_loop = false;
  // Each run of 8 invocations (llvmpipe's subgroup) covers 4 x 2 pixels, not
  // a row of 8: nearer rays, less lockstep waste (measured 2.5 %, docs/performance.md).
  bool footprint = true;
  // Bench and tests only: the highlight through pow even when shininess is a
  // power of two (which otherwise compiles to squarings; shininess_squarings).
  bool general_shininess = false;
  Blend blend;               // edge-blend ramps of the tile (wall overlaps); none by default
  // Tests only: the 64-bit counters start at this value instead of 0, so a
  // cheap frame can show that the totals carry past 2^32 (docs/robustness.md).
  std::uint64_t counter_start = 0;
  // Refinement at rest (common/refinement.hpp). seed_refinement: this frame's
  // tile becomes the accumulation that passes start from (the daemon's
  // frames; not references). interleave: a pass that renders only the
  // lattice `offset` of a `stride` interleave with params (imageFactor 1)
  // into the accumulation and returns it as the tile; it needs a seed of the
  // same camera, view, volume and transfer function (has_refinement_seed).
  bool seed_refinement = false;
  struct Interleave {
    std::uint32_t stride = 1;
    LatticeOffset offset;
  };
  std::optional<Interleave> interleave;
};

class RayCaster {
 public:
  explicit RayCaster(vk::Device& device);

  // Uploads the volume. Fails (and keeps the previous volume) when a side is
  // over the device's 3D-texture limit; the message names the volume.
  Status set_volume(const Volume& volume);
  void set_transfer_function(const TransferFunction& tf);

  // Renders `view.tile` of the wall. Fails on invalid parameters or view,
  // when no volume/transfer function was set (the GPU state is unchanged
  // then), when the view's rays could have more segments than float32 indexes
  // exactly or count more than the 32-bit lane and subgroup counters hold
  // (counter_bounds.hpp), and when the driver cut rays short (llvmpipe stops
  // a shader's loops after 65535 iterations: about 65000 samples per ray).
  Result<FrameResult> render(const Camera& camera, const TileView& view, const RenderParams& params,
                             const RenderOptions& options = {});

  const vk::Device& device() const { return device_; }
  // Whether a refinement pass of this camera and view can start from the
  // accumulation (a seeded frame of it, nothing changed since but passes).
  bool has_refinement_seed(const Camera& camera, const TileView& view) const;

  // The last frame's tile as the projector shows it: edge-blended when the
  // frame had blend ramps, else the same as FrameResult::image. Read from the
  // output buffer on demand (previews, wall captures).
  ImageRGBA8 read_shown_image() const;
  // Lets the host draw over the shown image of the last frame in place (the
  // plot overlay) before it is presented: rgba, width, height.
  template <class Edit>
  void edit_shown_image(const Edit& edit) {
    if (last_width_ == 0 || last_height_ == 0) return;
    output_.invalidate();
    edit(output_.mapped_as<std::uint8_t>() + shown_offset_, last_width_, last_height_);
    output_.flush();
  }
  // Where that image lies on the GPU (for presenting without a host copy).
  VkBuffer output_buffer() const { return output_.get(); }
  VkDeviceSize shown_image_offset() const { return shown_offset_; }
  // 64-bit hash of the current volume's voxels, dims, spacing and value range
  // (for reference caches); 0 before a volume is set.
  std::uint64_t volume_fingerprint() const { return volume_fingerprint_; }
  std::size_t pipelines_created() const { return raycast_.pipelines_created(); }

  // Memory of what the ray caster holds for the volume (for benchmarks).
  struct MemoryUse {
    std::size_t volume_bytes = 0;      // the scalar texture
    std::size_t gradient_bytes = 0;    // the precomputed-gradient texture, 0 until built
    std::size_t occupancy_bytes = 0;   // the occupancy grid
    std::size_t bricks = 0, empty_bricks = 0;  // under the current transfer function
    double gradient_build_ms = 0.0;    // host time to compute the gradients
    std::size_t preintegration_bytes = 0;   // the pre-integration table, 0 until built
    double preintegration_build_ms = 0.0;   // host time of its last build (per TF and sampleDist)
    std::size_t preintegration_builds = 0;  // tables built so far (not counting the cache's reuses)
  };
  MemoryUse memory_use() const { return memory_; }
  // The most the precomputed gradients may take: a quarter of device memory.
  std::size_t gradient_budget() const;

 private:
  void ensure_frame_buffers(std::size_t lowres_samples, std::size_t tile_pixels);
  void ensure_accumulation(std::size_t tile_pixels);
  FrameUniforms make_uniforms(const Camera& camera, const TileView& view, const RenderParams& params,
                              const LowResGrid& grid, const RenderOptions& options) const;
  std::uint32_t row_stride(std::uint32_t groups_y) const;
  void upload_occupancy();
  void upload_tf_texels(double alpha_exponent);
  void ensure_preintegration(double sample_dist);
  void ensure_gradients();

  vk::Device& device_;
  vk::ComputeProgram raycast_;
  vk::ComputeProgram upscale_;
  vk::CommandContext commands_;
  vk::TimestampQueries timestamps_;
  vk::Sampler linear_sampler_;
  vk::Image volume_image_;
  vk::Image tf_image_;
  vk::Image gradient_image_;   // built on the first frame that uses it
  vk::Image placeholder_image_;  // bound to unused texture slots (validation wants every slot written)
  vk::Image placeholder_2d_;     // the same for the 2D slot
  vk::Image preint_image_;       // the pre-integration table, built on the first frame that uses it
  double preint_length_ = -1.0;  // the sampleDist it was built for (-1: stale)
  // The last few tables of this TF by sampleDist, so a controller that moves
  // between a few steps (issue 15's budget) uploads instead of rebuilding.
  std::vector<PreintegrationTable> preint_cache_;
  vk::Buffer occupancy_;
  BrickRanges brick_ranges_;
  std::vector<float> normalised_floats_;  // Float32 volumes: the texels as uploaded
  float gradient_scale_ = 1.0f, gradient_bias_ = 0.0f;
  MemoryUse memory_;
  vk::Buffer uniforms_;
  vk::Buffer counters_;
  vk::Buffer lowres_;
  vk::Buffer output_;
  vk::Buffer accumulation_;  // the tile refinement passes write into (unblended RGBA8)
  struct Seed {
    Camera camera;
    TileView view;
    std::uint64_t scene = 0;  // scene_serial_ when seeded
  };
  std::optional<Seed> seed_;
  std::uint64_t scene_serial_ = 0;  // counts volume and transfer-function changes
  std::unique_ptr<UtilSampler> util_;
  GpuClock clock_;
  std::optional<Volume> volume_meta_;  // the volume (voxels kept for the gradients)
  std::uint64_t volume_fingerprint_ = 0;
  VkDeviceSize shown_offset_ = 0;
  std::uint32_t last_width_ = 0, last_height_ = 0;
  std::optional<TransferFunction> tf_;
  std::vector<glm::vec4> tf_table_;  // tf_ baked (classifies the bricks; the texture's second half)
  // The texture's first half holds alpha' = 1 - (1 - alpha)^tf_alpha_exponent_
  // (the last sampleDist rendered with the opacity table), its second tf_table_.
  double tf_alpha_exponent_ = 1.0;
};

}  // namespace voltune
