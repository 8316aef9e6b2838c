#include "display/raycaster.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <span>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <voltune/shader_registry.hpp>

#include "display/counter_bounds.hpp"
#include "display/gradient_volume.hpp"
#include "common/preintegration.hpp"
#include "common/protocol.hpp"
#include "common/gpu/check.hpp"

namespace voltune {

namespace {

constexpr vk::BindingDecl kBindings[] = {
    {binding::kFrame, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, "frame"},
    {binding::kVolume, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, "volume"},
    {binding::kTransferFunction, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, "transfer_function"},
    {binding::kLowRes, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, "lowres"},
    {binding::kCounters, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, "counters"},
    {binding::kOccupancy, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, "occupancy"},
    {binding::kGradient, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, "gradient"},
    {binding::kPreintegration, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, "preintegration"},
    {binding::kOutput, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, "output"},
    {binding::kCamera, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, "camera"},
};
constexpr vk::BindingDecl kUpscaleBindings[] = {
    {binding::kFrame, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, "frame"},
    {binding::kLowRes, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, "lowres"},
    {binding::kOutput, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, "output"},
    {binding::kAccumulation, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, "accumulation"},
};

enum Query : std::uint32_t { kRaycastBegin = 0, kRaycastEnd = 1, kUpscaleEnd = 2, kQueryCount = 3 };

Float4 f4(const glm::dvec3& v, double w = 0.0) {
  return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z), static_cast<float>(w)};
}

std::uint32_t groups(std::uint32_t n) { return (n + kWorkgroupSize - 1) / kWorkgroupSize; }

VkFormat texture_format(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8: return VK_FORMAT_R8_UNORM;
    case VoxelType::UInt16: return VK_FORMAT_R16_UNORM;
    case VoxelType::Float32: return VK_FORMAT_R32_SFLOAT;
  }
  return VK_FORMAT_UNDEFINED;
}

// FNV-1a over 8-byte words of the voxels, then the shape and value map.
std::uint64_t fingerprint(const Volume& v) {
  std::uint64_t h = 14695981039346656037ull;
  const auto mix = [&h](std::uint64_t word) {
    h ^= word;
    h *= 1099511628211ull;
  };
  const std::size_t words = v.voxels.size() / 8;
  for (std::size_t i = 0; i < words; ++i) {
    std::uint64_t w;
    std::memcpy(&w, v.voxels.data() + i * 8, 8);
    mix(w);
  }
  for (std::size_t i = words * 8; i < v.voxels.size(); ++i) mix(std::to_integer<std::uint64_t>(v.voxels[i]));
  for (auto d : v.dims) mix(d);
  for (double x : {v.spacing.x, v.spacing.y, v.spacing.z, v.value_min, v.value_max, v.source_offset}) {
    std::uint64_t bits;
    std::memcpy(&bits, &x, 8);
    mix(bits);
  }
  mix(static_cast<std::uint64_t>(v.type));
  return h;
}

}  // namespace

RayCaster::RayCaster(vk::Device& device)
    : device_(device),
      raycast_(device, shaders::shader_spirv(shaders::ShaderId::raycast), kBindings,
               spec_ids(kRaycastConstants), 0, "raycast"),
      upscale_(device, shaders::shader_spirv(shaders::ShaderId::upscale), kUpscaleBindings, spec_ids(kUpscaleConstants),
               0, "upscale"),
      commands_(device, "raycaster.frame"),
      timestamps_(device, kQueryCount, "raycaster.timestamps"),
      linear_sampler_(vk::create_sampler(device, {VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
                                                  "raycaster.linear_clamp"})),
      util_(make_util_sampler(device.info())),
      clock_(device) {
  // Also a storage buffer: the ray caster reads the camera from it (binding::kCamera).
  uniforms_ = vk::create_buffer(device, {sizeof(FrameUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                         vk::MemoryDomain::Upload, "raycaster.uniforms"});
  counters_ = vk::create_buffer(device, {kCounterSlots * kCounterSlotBytes,
                                         VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                         vk::MemoryDomain::Readback, "raycaster.counters"});
  raycast_.bind_buffer(binding::kFrame, uniforms_.get());
  raycast_.bind_buffer(binding::kCamera, uniforms_.get());
  raycast_.bind_buffer(binding::kCounters, counters_.get());
  upscale_.bind_buffer(binding::kFrame, uniforms_.get());
  // Until a volume and transfer function arrive: one occupied brick and a
  // 1-texel gradient texture, so every binding is valid.
  placeholder_image_ = vk::create_image(device, {VK_IMAGE_TYPE_3D, VK_FORMAT_R8G8B8A8_UNORM, {1, 1, 1},
                                                 VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                                 "raycaster.placeholder_gradient"});
  const std::byte zero[4] = {};
  vk::upload_image(device, placeholder_image_, zero);
  raycast_.bind_image(binding::kGradient, placeholder_image_.view(), linear_sampler_.get());
  placeholder_2d_ = vk::create_image(device, {VK_IMAGE_TYPE_2D, VK_FORMAT_R8G8B8A8_UNORM, {1, 1, 1},
                                              VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                              "raycaster.placeholder_preintegration"});
  vk::upload_image(device, placeholder_2d_, zero);
  raycast_.bind_image(binding::kPreintegration, placeholder_2d_.view(), linear_sampler_.get());
  brick_ranges_.bricks = {1, 1, 1};
  brick_ranges_.min = {0.0f};
  brick_ranges_.max = {1.0f};
  upload_occupancy();
}

std::size_t RayCaster::gradient_budget() const { return device_.info().device_local_bytes / 4; }

void RayCaster::upload_occupancy() {
  std::vector<std::uint32_t> occupied(brick_ranges_.count(), 1u);
  if (!tf_table_.empty()) occupied = classify_bricks(brick_ranges_, tf_table_);
  const VkDeviceSize bytes = std::max<std::size_t>(occupied.size(), 1) * sizeof(std::uint32_t);
  if (occupancy_.size() < bytes) {
    device_.wait_idle();
    occupancy_ = vk::create_buffer(device_, {bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryDomain::Upload,
                                             "raycaster.occupancy"});
    raycast_.bind_buffer(binding::kOccupancy, occupancy_.get());
  }
  const auto distance = brick_distances(occupied, brick_ranges_.bricks);
  std::memcpy(occupancy_.mapped(), distance.data(), distance.size() * sizeof(std::uint32_t));
  occupancy_.flush();
  memory_.occupancy_bytes = occupied.size() * sizeof(std::uint32_t);
  memory_.bricks = occupied.size();
  memory_.empty_bricks = static_cast<std::size_t>(std::count(occupied.begin(), occupied.end(), 0u));
}

void RayCaster::ensure_gradients() {
  if (gradient_image_) return;
  const Volume& vol = *volume_meta_;
  const PackedGradients g = build_packed_gradients(vol, normalised_floats_);
  device_.wait_idle();
  gradient_image_ = vk::create_image(device_, {VK_IMAGE_TYPE_3D, g.format, {vol.dims[0], vol.dims[1], vol.dims[2]},
                                               VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                               "gradients " + vol.description});
  vk::upload_image(device_, gradient_image_, g.texels);
  raycast_.bind_image(binding::kGradient, gradient_image_.view(), linear_sampler_.get());
  gradient_scale_ = g.scale;
  gradient_bias_ = g.bias;
  memory_.gradient_bytes = g.texels.size();
  memory_.gradient_build_ms = g.build_ms;
}

Status RayCaster::set_volume(const Volume& volume) {
  ++scene_serial_;  // the accumulation shows the old volume (also when this call fails: safe)
  const std::uint32_t limit = device_.info().max_image_dimension_3d;
  for (int a = 0; a < 3; ++a) {
    if (volume.dims[a] == 0 || volume.dims[a] > limit) {
      return make_error("volume '" + volume.description + "' is " + std::to_string(volume.dims[0]) + "x" +
                        std::to_string(volume.dims[1]) + "x" + std::to_string(volume.dims[2]) +
                        " but 3D textures on '" + device_.info().name + "' are at most " +
                        std::to_string(limit) + " per side");
    }
  }
  // Float volumes are normalised here, in double, and uploaded as texels in
  // [0, 1] with the identity value map: the same affine map the shader would
  // apply after filtering, but the texture never holds values whose
  // difference overflows a float32 filter (+-FLT_MAX neighbours), and the
  // shader never sees a scale below FLT_MIN (range 2 FLT_MAX: 1.5e-39, a
  // denormal that GPUs flush to zero). NaN and Inf voxels, which
  // load_volume already rejects, are refused here too (docs/robustness.md).
  std::vector<float> normalised;
  if (volume.type == VoxelType::Float32) {
    const std::size_t n = volume.voxel_count();
    if (volume.voxels.size() != n * sizeof(float)) {
      return make_error("volume '" + volume.description + "' has " + std::to_string(volume.voxels.size()) +
                        " bytes of voxels, expected " + std::to_string(n * sizeof(float)));
    }
    normalised.resize(n);
    std::memcpy(normalised.data(), volume.voxels.data(), n * sizeof(float));
    const double scale = volume.normalise_scale(), bias = volume.normalise_bias();
    std::size_t bad = 0;
    for (float& v : normalised) {
      if (!std::isfinite(v)) {
        ++bad;
        continue;
      }
      v = static_cast<float>(std::clamp(static_cast<double>(v) * scale + bias, 0.0, 1.0));
    }
    if (bad > 0) {
      return make_error("volume '" + volume.description + "' has " + std::to_string(bad) +
                        " NaN or Inf voxels; they are rejected, never rendered");
    }
  }
  const VkFormat format = texture_format(volume.type);
  if (!device_.supports_linear_filter(format)) {
    return make_error(std::string("device '") + device_.info().name + "' cannot filter " +
                      to_string(volume.type) + " 3D textures linearly (volume '" + volume.description + "')");
  }
  device_.wait_idle();
  volume_image_ = vk::create_image(device_, {VK_IMAGE_TYPE_3D, format,
                                             {volume.dims[0], volume.dims[1], volume.dims[2]},
                                             VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                             "volume " + volume.description});
  if (normalised.empty()) {
    vk::upload_image(device_, volume_image_, volume.voxels);
  } else {
    vk::upload_image(device_, volume_image_, std::as_bytes(std::span(normalised)));
  }
  raycast_.bind_image(binding::kVolume, volume_image_.view(), linear_sampler_.get());
  volume_fingerprint_ = fingerprint(volume);
  brick_ranges_ = compute_brick_ranges(volume, normalised);
  gradient_image_ = {};
  raycast_.bind_image(binding::kGradient, placeholder_image_.view(), linear_sampler_.get());
  memory_ = {};
  memory_.volume_bytes = volume.voxel_count() * voxel_size(volume.type);
  normalised_floats_ = std::move(normalised);
  // The voxels stay on the host: precomputed gradients are built from them
  // on the first frame that asks for them (float volumes from their
  // normalised texels, so the source floats are not kept twice).
  Volume meta = volume;
  if (volume.type == VoxelType::Float32) {
    // The texels are normalised already (a constant volume to 0 everywhere).
    meta.value_min = 0.0;
    meta.value_max = 1.0;
    meta.voxels.clear();
    meta.voxels.shrink_to_fit();
  }
  volume_meta_ = std::move(meta);
  upload_occupancy();
  return ok_status();
}

void RayCaster::set_transfer_function(const TransferFunction& tf) {
  device_.wait_idle();
  ++scene_serial_;  // the accumulation shows the old TF
  tf_table_ = tf.bake(kTransferFunctionSize);
  tf_image_ = vk::create_image(device_, {VK_IMAGE_TYPE_1D, VK_FORMAT_R32G32B32A32_SFLOAT,
                                         {2 * kTransferFunctionSize, 1, 1},
                                         VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                         "transfer function " + tf.name});
  upload_tf_texels(1.0);
  raycast_.bind_image(binding::kTransferFunction, tf_image_.view(), linear_sampler_.get());
  preint_length_ = -1.0;  // the pre-integration table follows on its next use
  preint_cache_.clear();
  tf_ = tf;
  upload_occupancy();
}

void RayCaster::ensure_preintegration(double sample_dist) {
  if (preint_image_ && preint_length_ == sample_dist) return;
  // Rebuilt when the step or the TF changes (set_transfer_function drops
  // the cache); a few ms of host time, counted into the frame that needed it.
  constexpr std::size_t kCachedTables = 4;
  auto hit = std::find_if(preint_cache_.begin(), preint_cache_.end(),
                          [&](const PreintegrationTable& t) { return t.length == sample_dist; });
  if (hit == preint_cache_.end()) {
    if (preint_cache_.size() == kCachedTables) preint_cache_.erase(preint_cache_.begin());
    preint_cache_.push_back(build_preintegration_table(*tf_, sample_dist, kPreintegrationSize));
    hit = preint_cache_.end() - 1;
    memory_.preintegration_build_ms = hit->build_ms;
    ++memory_.preintegration_builds;
  }
  device_.wait_idle();
  if (!preint_image_) {
    preint_image_ = vk::create_image(device_, {VK_IMAGE_TYPE_2D, VK_FORMAT_R32G32B32A32_SFLOAT,
                                               {kPreintegrationSize, kPreintegrationSize, 1},
                                               VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                               "pre-integration " + tf_->name});
    raycast_.bind_image(binding::kPreintegration, preint_image_.view(), linear_sampler_.get());
  }
  vk::upload_image(device_, preint_image_, std::as_bytes(std::span(hit->texels)));
  preint_length_ = sample_dist;
  memory_.preintegration_bytes = hit->texels.size() * sizeof(glm::vec4);
}

void RayCaster::upload_tf_texels(double alpha_exponent) {
  // First half: alpha' = 1 - (1 - alpha)^e per entry, in double; for e =
  // sampleDist a whole segment's opacity (the shader skips the per-sample
  // exp2/log2). Second half: the TF as baked (per-sample correction, and the
  // exact opacity of a ray's shorter last segment).
  std::vector<glm::vec4> texels = tf_table_;
  for (auto& t : texels) {
    const double a = t.a;
    if (a <= 0.0 || a >= 1.0) continue;
    // Never rounds a visible entry to 0: the occupancy grid classified by the TF's alpha.
    t.a = std::max(static_cast<float>(-std::expm1(alpha_exponent * std::log1p(-a))),
                   std::numeric_limits<float>::min());
  }
  texels.insert(texels.end(), tf_table_.begin(), tf_table_.end());
  device_.wait_idle();
  vk::upload_image(device_, tf_image_, std::as_bytes(std::span(texels)));
  tf_alpha_exponent_ = alpha_exponent;
}

ImageRGBA8 RayCaster::read_shown_image() const {
  ImageRGBA8 image(last_width_, last_height_);
  if (!image.pixels.empty()) {
    output_.invalidate();
    std::memcpy(image.pixels.data(), output_.mapped_as<std::uint8_t>() + shown_offset_, image.pixels.size());
  }
  return image;
}

void RayCaster::ensure_frame_buffers(std::size_t lowres_samples, std::size_t tile_pixels) {
  const VkDeviceSize lowres_bytes = std::max<std::size_t>(lowres_samples, 1) * sizeof(float) * 4;
  const VkDeviceSize output_bytes = std::max<std::size_t>(tile_pixels, 1) * sizeof(std::uint32_t);
  if (lowres_.size() < lowres_bytes) {
    device_.wait_idle();
    lowres_ = vk::create_buffer(device_, {lowres_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                          vk::MemoryDomain::Device, "raycaster.lowres"});
    raycast_.bind_buffer(binding::kLowRes, lowres_.get());
    upscale_.bind_buffer(binding::kLowRes, lowres_.get());
  }
  if (output_.size() < output_bytes) {
    device_.wait_idle();
    output_ = vk::create_buffer(device_, {output_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                          vk::MemoryDomain::Readback, "raycaster.output"});
    upscale_.bind_buffer(binding::kOutput, output_.get());
    raycast_.bind_buffer(binding::kOutput, output_.get());
  }
}

void RayCaster::ensure_accumulation(std::size_t tile_pixels) {
  const VkDeviceSize bytes = std::max<std::size_t>(tile_pixels, 1) * sizeof(std::uint32_t);
  if (accumulation_.size() >= bytes) return;
  device_.wait_idle();
  seed_.reset();  // a new buffer holds no tile
  accumulation_ = vk::create_buffer(device_, {bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                              vk::MemoryDomain::Device, "raycaster.accumulation"});
  upscale_.bind_buffer(binding::kAccumulation, accumulation_.get());
}

namespace {
bool same_camera(const Camera& a, const Camera& b) {
  return a.eye == b.eye && a.forward == b.forward && a.up == b.up && a.fovy_deg == b.fovy_deg;
}
bool same_view(const TileView& a, const TileView& b) {
  return a.wall_width == b.wall_width && a.wall_height == b.wall_height && a.tile == b.tile;
}
}  // namespace

bool RayCaster::has_refinement_seed(const Camera& camera, const TileView& view) const {
  return seed_ && seed_->scene == scene_serial_ && same_camera(seed_->camera, camera) && same_view(seed_->view, view);
}

std::uint32_t RayCaster::row_stride(std::uint32_t groups_y) const {
  // Only CPU devices split a dispatch into one contiguous block per thread;
  // GPUs keep neighbouring rows together for cache locality.
  if (device_.info().kind != vk::DeviceKind::Cpu || groups_y < 3) return 1;
  auto s = static_cast<std::uint32_t>(std::lround(groups_y * 0.6180339887));
  while (std::gcd(s, groups_y) != 1) ++s;
  return s % groups_y == 0 ? 1 : s;
}

FrameUniforms RayCaster::make_uniforms(const Camera& camera, const TileView& view, const RenderParams& p,
                                       const LowResGrid& grid, const RenderOptions& options) const {
  const Volume& vol = *volume_meta_;
  const Box box = centred_box(vol.extent());
  const ImagePlane plane = image_plane(camera, view.wall_width, view.wall_height);
  const double ref_step = vol.min_spacing();
  FrameUniforms u;
  u.eye = f4(camera.eye);
  u.forward = f4(plane.forward);
  u.right = f4(plane.right);
  u.up = f4(plane.up);
  u.box_min = f4(box.min);
  u.box_max = f4(box.max);
  u.inv_extent = f4(1.0 / (box.max - box.min));
  u.voxel_tc = f4(1.0 / glm::dvec3(vol.dims[0], vol.dims[1], vol.dims[2]));
  u.grad_scale = f4(0.5 / vol.spacing);
  u.background = f4(p.background, 1.0);
  u.lighting = {static_cast<float>(p.lighting.ambient), static_cast<float>(p.lighting.diffuse),
                static_cast<float>(p.lighting.specular), static_cast<float>(p.lighting.shininess)};
  // Flat-gradient threshold: a change of 1e-6 of the value range per voxel.
  u.value_map = {static_cast<float>(vol.normalise_scale()), static_cast<float>(vol.normalise_bias()),
                 static_cast<float>(kTransferFunctionSize), static_cast<float>(1e-6 / ref_step)};
  u.march = {static_cast<float>(p.sample_dist * ref_step), static_cast<float>(1.0 / ref_step),
             static_cast<float>(p.ert_threshold), static_cast<float>(p.image_factor)};
  u.grid = {view.wall_width, view.wall_height, grid.grid_width, grid.grid_height};
  u.lowres = {grid.origin_x, grid.origin_y, grid.width, grid.height};
  u.tile = {view.tile.x, view.tile.y, view.tile.width, view.tile.height};
  const auto& il = options.interleave;
  u.misc = {p.ess_factor, options.balance_rows ? row_stride(groups(grid.height)) : 1u, il ? il->stride : 0u,
            il ? il->offset.x | (il->offset.y << 16) : 0u};
  u.blend = {options.blend.left, options.blend.right, options.blend.top, options.blend.bottom};
  const auto b = static_cast<float>(kBrickSize);
  u.brick_map = {static_cast<float>(vol.dims[0]) / b, static_cast<float>(vol.dims[1]) / b,
                 static_cast<float>(vol.dims[2]) / b, 0.5f / b};
  u.bricks = {brick_ranges_.bricks[0], brick_ranges_.bricks[1], brick_ranges_.bricks[2], 0};
  u.gradient_map = {gradient_scale_, gradient_bias_, 0.0f, 0.0f};
  return u;
}

Result<FrameResult> RayCaster::render(const Camera& camera, const TileView& view, const RenderParams& params,
                                      const RenderOptions& options) {
  if (!volume_meta_) return make_error("render: no volume was set");
  if (!tf_) return make_error("render: no transfer function was set");
  if (auto s = validate(params); !s) return s.error();
  if (auto s = validate(view); !s) return s.error();
  if (const auto& il = options.interleave) {
    if (il->stride < 1 || il->stride > protocol::kMaxRefineStride || il->offset.x >= il->stride ||
        il->offset.y >= il->stride) {
      return make_error("render: refinement pass at offset " + std::to_string(il->offset.x) + "," +
                        std::to_string(il->offset.y) + " of stride " + std::to_string(il->stride) +
                        " (stride 1.." + std::to_string(protocol::kMaxRefineStride) + ", offsets below it)");
    }
    if (params.image_factor != 1.0) return make_error("render: a refinement pass renders at imageFactor 1");
    if (!has_refinement_seed(camera, view)) {
      return make_error("render: a refinement pass needs a seeded frame of the same camera, tile, volume and "
                        "transfer function first");
    }
  }
  const LowResGrid grid = options.interleave
                              ? lattice_grid(view, options.interleave->stride, options.interleave->offset)
                              : low_res_grid(view, params.image_factor);
  const double step = params.sample_dist * volume_meta_->min_spacing();
  const CounterBounds bounds = counter_bounds(volume_meta_->extent(), step,
                                              // counts are summed in 32 bits per workgroup
                                              std::max(device_.info().subgroup_size, kWorkgroupSize * kWorkgroupSize),
                                              std::uint64_t{grid.width} * grid.height);
  if (!bounds.fits()) {
    return make_error("render: sampleDist " + std::to_string(params.sample_dist) + " on volume '" +
                      volume_meta_->description + "' gives rays of up to " +
                      std::to_string(static_cast<std::uint64_t>(bounds.segments_per_ray)) +
                      " segments, more than the ray caster indexes exactly in float32 (2^24) or counts in "
                      "32-bit lanes (docs/robustness.md); use a larger sampleDist");
  }

  const auto start = std::chrono::steady_clock::now();
  const auto ms_since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  };
  FrameResult result;
  result.timings.start_ns = monotonic_now_ns();
  result.variant = choose_variant(params, *tf_,
                                  {options.counters, packed_gradient_bytes(*volume_meta_), gradient_budget()});
  result.grid = grid;
  const ShaderVariant& v = result.variant.variant;
  const std::size_t lowres_samples = std::size_t{result.grid.width} * result.grid.height;
  const std::size_t tile_pixels = std::size_t{view.tile.width} * view.tile.height;
  const bool blended = options.blend != Blend{};
  ensure_frame_buffers(lowres_samples, tile_pixels * (blended ? 2 : 1));
  // Only frames that seed or refine use the tile-sized accumulation (a bench
  // or a reference of a 10800 x 4096 wall would hold 177 MB for nothing);
  // the others keep the binding valid with what is there.
  ensure_accumulation(options.seed_refinement || options.interleave ? tile_pixels : 1);

  if (options.blend.left + options.blend.right > view.tile.width ||
      options.blend.top + options.blend.bottom > view.tile.height) {
    return make_error("blend ramps are wider than the tile");
  }
  if (v.pregrad) ensure_gradients();  // once per volume; its time counts into this frame
  // The baked half follows the step (off: the shader reads the TF's own half).
  if (v.opacity_table && params.sample_dist != tf_alpha_exponent_) upload_tf_texels(params.sample_dist);
  if (v.preintegrated) ensure_preintegration(params.sample_dist);
  const FrameUniforms u = make_uniforms(camera, view, params, result.grid, options);
  std::memcpy(uniforms_.mapped(), &u, sizeof(u));
  uniforms_.flush();

  // Image factor 1 without blend ramps: the samples are the tile's pixels
  // (low_res_grid), so the ray caster writes them and the upscale pass is skipped.
  const bool direct = result.grid.width == view.tile.width && result.grid.height == view.tile.height &&
                      result.grid.origin_x == view.tile.x && result.grid.origin_y == view.tile.y && !blended &&
                      !options.interleave;
  const std::int32_t squarings =
      v.shading && !options.general_shininess ? shininess_squarings(params.lighting.shininess) : -1;
  VkPipeline raycast = raycast_.pipeline(
      spec_values(kRaycastConstants, RaycastKey{v, options.split_loop, options.footprint, direct, squarings}));
  VkPipeline upscale = upscale_.pipeline(spec_values(kUpscaleConstants, UpscaleKey{params.image_factor == 1.0, blended, options.interleave.has_value(), options.seed_refinement}));

  // A frame that writes the accumulation leaves no seed behind if it fails
  // (cut rays, a device error): the next pass then starts from a fresh seed.
  std::optional<Seed> kept_seed;
  if (options.seed_refinement || options.interleave) kept_seed = std::exchange(seed_, std::nullopt);
  VkCommandBuffer cmd = commands_.begin();
  timestamps_.reset(cmd);
  vkCmdFillBuffer(cmd, counters_.get(), 0, VK_WHOLE_SIZE, 0);
  if (options.counter_start != 0) {
    // Tests: slot 0 starts at the seed, the others at 0.
    vk::memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                       VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    const std::uint64_t s0 = options.counter_start;
    const GpuCounters seed{s0, s0, s0, s0, s0, s0, 0};
    vkCmdUpdateBuffer(cmd, counters_.get(), 0, sizeof(seed), &seed);
  }
  vk::memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                     VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  timestamps_.write(cmd, kRaycastBegin, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, raycast);
  VkDescriptorSet set = raycast_.descriptor_set();
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, raycast_.layout(), 0, 1, &set, 0, nullptr);
  vkCmdDispatch(cmd, groups(result.grid.width), groups(result.grid.height), 1);
  timestamps_.write(cmd, kRaycastEnd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
  vk::memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                     VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
  if (!direct) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, upscale);
    VkDescriptorSet upscale_set = upscale_.descriptor_set();
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, upscale_.layout(), 0, 1, &upscale_set, 0, nullptr);
    vkCmdDispatch(cmd, groups(view.tile.width), groups(view.tile.height), 1);
  } else if (options.seed_refinement) {  // the ray caster wrote the tile: keep a copy for refinement
    vk::memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                       VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    const VkBufferCopy copy{0, 0, tile_pixels * 4};
    vkCmdCopyBuffer(cmd, output_.get(), accumulation_.get(), 1, &copy);
    vk::memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                       VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  }
  timestamps_.write(cmd, kUpscaleEnd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
  vk::memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                     VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
  result.timings.breakdown.upload_ms = ms_since(start);
  const auto gpu_start = std::chrono::steady_clock::now();
  util_->begin_frame();
  commands_.submit_and_wait();
  result.util = util_->end_frame();
  result.timings.breakdown.gpu_ms = ms_since(gpu_start);

  const auto readback_start = std::chrono::steady_clock::now();
  output_.invalidate();
  result.image = ImageRGBA8(view.tile.width, view.tile.height);
  std::memcpy(result.image.pixels.data(), output_.mapped(), tile_pixels * 4);
  shown_offset_ = blended ? tile_pixels * 4 : 0;
  last_width_ = view.tile.width;
  last_height_ = view.tile.height;
  counters_.invalidate();
  GpuCounters c{0, 0, 0, 0, 0, 0, 0};
  for (std::uint32_t i = 0; i < kCounterSlots; ++i) {
    GpuCounters slot;
    std::memcpy(&slot, counters_.mapped_as<std::uint8_t>() + i * kCounterSlotBytes, sizeof(slot));
    c.rays += slot.rays;
    c.samples += slot.samples;
    c.non_empty += slot.non_empty;
    c.ert_rays += slot.ert_rays;
    c.td += slot.td;
    c.iterations += slot.iterations;
    c.cut_rays += slot.cut_rays;
  }
  if (c.cut_rays > 0) {
    return make_error("render: the device '" + device_.info().name + "' cut " + std::to_string(c.cut_rays) +
                      " rays short (llvmpipe ends a shader's loops after 65535 iterations in all); this view "
                      "needs up to " + std::to_string(static_cast<std::uint64_t>(bounds.segments_per_ray)) +
                      " samples per ray: use a larger sampleDist on this device");
  }
  if (v.counters) result.counters = c;
  const auto ticks = timestamps_.read();
  if (!ticks.empty()) {
    const auto& info = device_.info();
    result.timings.gpu_begin_ticks = ticks[kRaycastBegin];
    result.timings.gpu_end_ticks = ticks[kRaycastEnd];
    result.timings.time_ms = vk::ticks_to_ms(
        vk::timestamp_ticks(ticks[kRaycastBegin], ticks[kRaycastEnd], info.timestamp_valid_bits),
        info.timestamp_period_ns);
    result.timings.upscale_ms = vk::ticks_to_ms(
        vk::timestamp_ticks(ticks[kRaycastEnd], ticks[kUpscaleEnd], info.timestamp_valid_bits),
        info.timestamp_period_ns);
    clock_.calibrate();
    result.timings.gpu_start_ns = clock_.to_monotonic_ns(ticks[kRaycastBegin]);
    result.timings.gpu_end_ns = clock_.to_monotonic_ns(ticks[kRaycastEnd]);
  }
  result.timings.breakdown.readback_ms = ms_since(readback_start);
  result.timings.frame_ms = ms_since(start);
  result.timings.end_ns = monotonic_now_ns();
  if (options.seed_refinement) seed_ = Seed{camera, view, scene_serial_};
  if (options.interleave) seed_ = kept_seed;  // the pass refined the seeded tile
  return result;
}

}  // namespace voltune
