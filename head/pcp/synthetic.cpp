#include "head/pcp/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace voltune::pcp {

namespace {

// SplitMix64: a hash good enough to draw noise from (seed, node, frame, stream).
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

struct Draw {
  std::uint64_t key;
  double uniform(std::uint64_t stream) const {  // (0, 1)
    const std::uint64_t h = mix(key ^ mix(stream));
    return (static_cast<double>(h >> 11) + 0.5) / 9007199254740992.0;
  }
  double normal(std::uint64_t stream) const {  // Box-Muller
    return std::sqrt(-2.0 * std::log(uniform(2 * stream))) * std::cos(2.0 * std::numbers::pi * uniform(2 * stream + 1));
  }
};

Draw draw(std::uint64_t seed, std::size_t node, std::uint64_t frame) {
  return {mix(mix(mix(seed) ^ static_cast<std::uint64_t>(node)) ^ frame)};
}

// Measured on lavapipe (docs/performance.md, jet:720x320x320 "all" at sampleDist 0.5).
constexpr double kSamplesPerRay = 74.0;       // per covered ray at sampleDist 0.5, ERT on
constexpr double kNsShaded = 17.2, kNsUnshaded = 12.3;
constexpr double kNoErtSamples = 1.19;        // no-ert / all samples
constexpr double kNoEssTime = 1.15;           // no-ess / all time
constexpr double kCentralTime = 2.45;         // central / precomputed gradients
constexpr double kNonEmptyShare = 0.85;       // non_empty / samples
constexpr double kOverheadMs = 1.6;           // upload, readback, present around the kernel

}  // namespace

std::size_t slow_node_count(const SyntheticSpec& spec) {
  if (spec.slow_nodes != static_cast<std::size_t>(-1)) return std::min(spec.slow_nodes, spec.nodes);
  if (spec.nodes < 3) return 0;
  return std::max<std::size_t>(1, spec.nodes / 33);
}

std::vector<std::size_t> synthetic_slow_nodes(const SyntheticSpec& spec) {
  std::vector<std::size_t> all(spec.nodes);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  // A partial Fisher-Yates shuffle keyed by the seed.
  const std::size_t k = slow_node_count(spec);
  const Draw d = draw(spec.seed, 0x51ED, 0);
  for (std::size_t i = 0; i < k; ++i) {
    const auto j = i + static_cast<std::size_t>(d.uniform(i) * static_cast<double>(all.size() - i));
    std::swap(all[i], all[std::min(j, all.size() - 1)]);
  }
  all.resize(k);
  std::sort(all.begin(), all.end());
  return all;
}

std::string synthetic_node_id(std::size_t node) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "n%03zu", node);
  return buf;
}

SyntheticLayout synthetic_layout(const SyntheticSpec& spec) {
  SyntheticLayout l;
  const std::size_t n = std::max<std::size_t>(1, spec.nodes);
  const auto cols = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(n))));
  const std::size_t rows = (n + cols - 1) / cols;
  l.wall_width = static_cast<std::uint32_t>(cols) * spec.tile_width;
  l.wall_height = static_cast<std::uint32_t>(rows) * spec.tile_height;
  for (std::size_t r = 0; r < rows; ++r) {
    const std::size_t in_row = std::min(cols, n - r * cols);
    const std::uint32_t w = l.wall_width / static_cast<std::uint32_t>(in_row);
    for (std::size_t c = 0; c < in_row; ++c) {
      const std::uint32_t x = static_cast<std::uint32_t>(c) * w;
      const std::uint32_t width = c + 1 == in_row ? l.wall_width - x : w;
      l.tiles.push_back({x, static_cast<std::uint32_t>(r) * spec.tile_height, width, spec.tile_height});
    }
  }
  return l;
}

double synthetic_coverage(const SyntheticLayout& layout, std::size_t node) {
  // The volume fills most of the wall (a fly-through): a broad bump, 1 at
  // the centre, 0.75 in the corners.
  const PixelRect& t = layout.tiles[node];
  const double cx = (t.x + 0.5 * t.width) / layout.wall_width - 0.5;
  const double cy = (t.y + 0.5 * t.height) / layout.wall_height - 0.5;
  return std::clamp(1.0 - 0.5 * (cx * cx + cy * cy), 0.02, 1.0);
}

MetricRecord synthetic_record(const SyntheticSpec& spec, const SyntheticLayout& layout, std::size_t node,
                              std::uint64_t frame_id, const SyntheticScene& scene) {
  const RenderParams& p = scene.params;
  const Draw d = draw(spec.seed, node, frame_id);
  const Draw dn = draw(spec.seed, node, ~std::uint64_t{0});  // the node's own, every frame
  const auto slow = synthetic_slow_nodes(spec);
  const bool is_slow = std::binary_search(slow.begin(), slow.end(), node);

  MetricRecord r;
  r.node = synthetic_node_id(node);
  r.frame_id = frame_id;
  r.device = is_slow ? "synthetic GPU (throttled)" : "synthetic GPU";
  r.subgroup_size = 32;
  r.variant = "synthetic";
  r.volume = scene.volume;
  r.transfer_function = scene.transfer_function;
  r.camera = scene.camera;
  r.params = p;
  r.view = {layout.wall_width, layout.wall_height, layout.tiles[node]};
  r.lowres = low_res_grid(r.view, p.image_factor);
  // check_wire_ranges allows (w + 2)(h + 2) samples, low_res_grid gives a
  // tile inside the wall (w + 3)(h + 3) at imageFactor 1: trimmed to pass.
  r.lowres.width = std::min(r.lowres.width, r.view.tile.width + 2);
  r.lowres.height = std::min(r.lowres.height, r.view.tile.height + 2);

  const double coverage = synthetic_coverage(layout, node) * std::exp(0.02 * d.normal(1));
  const std::uint64_t rays = std::uint64_t{r.lowres.width} * r.lowres.height;
  const double covered = std::min(static_cast<double>(rays), static_cast<double>(rays) * coverage);
  double samples = covered * kSamplesPerRay * (0.5 / p.sample_dist) * (p.ert ? 1.0 : kNoErtSamples);
  samples = std::max(0.0, std::round(samples));
  double ns = p.shading ? kNsShaded : kNsUnshaded;
  if (!p.ess) ns *= kNoEssTime;
  if (p.gradients == GradientSource::Central) ns *= kCentralTime;
  // Per node: device spread (4 %) and the planted slowness; per frame: 6 % noise.
  double factor = std::exp(0.04 * dn.normal(2) + 0.06 * d.normal(3));
  if (is_slow) factor *= spec.slow_factor * (0.9 + 0.2 * dn.uniform(4));
  const double time_ms = 0.3 + samples * ns * 1e-6 * factor;
  const double upscale_ms = p.image_factor > 1.0 ? 0.4 * static_cast<double>(r.view.tile.width) * r.view.tile.height / 1e5 : 0.0;
  r.time_ms = time_ms;
  r.upscale_ms = p.image_factor > 1.0 ? std::optional<double>(upscale_ms) : std::nullopt;
  r.breakdown.upload_ms = 0.4 + 0.1 * d.uniform(5);
  r.breakdown.readback_ms = 0.6 + 0.1 * d.uniform(6);
  r.breakdown.present_ms = 0.2;
  r.breakdown.gpu_ms = time_ms + upscale_ms;
  r.frame_ms = r.breakdown.gpu_ms + kOverheadMs + 0.3 * d.uniform(7);
  r.start_ns = static_cast<std::int64_t>(frame_id) * 1'000'000'000 + static_cast<std::int64_t>(node) * 1000;
  r.end_ns = r.start_ns + static_cast<std::int64_t>(r.frame_ms * 1e6);
  r.util = std::clamp(45.0 + 40.0 * time_ms / (time_ms + kOverheadMs) + 3.0 * d.normal(8), 0.0, 100.0);
  r.util_source = "cpu";

  r.rays = rays;
  r.samples = static_cast<std::uint64_t>(samples);
  r.non_empty = static_cast<std::uint64_t>(std::round(samples * kNonEmptyShare));
  r.iterations = static_cast<std::uint64_t>(std::round(samples * 1.05));
  r.td = static_cast<std::uint64_t>(std::round(samples * 0.02 * (1.0 + 0.1 * d.uniform(9))));
  r.ert_rays = p.ert ? static_cast<std::uint64_t>(std::round(covered * 0.35)) : 0;
  r.ert_percent = rays > 0 ? 100.0 * static_cast<double>(*r.ert_rays) / static_cast<double>(rays) : 0.0;

  // Quality against the reference (sampleDist 0.25, imageFactor 1), as the
  // sweeps measured it: ~9 dB per doubling of the step, ~5 per image factor.
  const double psnr = 60.0 - 9.0 * std::log2(p.sample_dist / 0.25) - 5.0 * std::log2(p.image_factor) + 0.5 * d.normal(10);
  r.psnr = std::max(15.0, psnr);
  r.mssim = std::clamp(1.0 - 0.05 * std::pow(10.0, -(*r.psnr - 20.0) / 20.0), 0.0, 1.0);
  r.ssim = std::clamp(*r.mssim - 0.0005, 0.0, 1.0);
  r.mssim_scales = 5;
  r.reference = "synthetic";
  return r;
}

void for_each_session_record(const SyntheticSpec& spec, std::size_t rows, const SyntheticScene& scene,
                             const std::function<void(const MetricRecord&)>& f) {
  const SyntheticLayout layout = synthetic_layout(spec);
  static constexpr double kSampleDists[] = {0.25, 0.5, 1.0, 2.0};
  static constexpr double kImageFactors[] = {1.0, 2.0, 4.0};
  SyntheticScene s = scene;
  std::size_t made = 0;
  for (std::uint64_t frame = 1; made < rows; ++frame) {
    // One setting per frame of the wall, like a sweep's points.
    const Draw d = draw(spec.seed, 0x5EE9, frame);
    s.params = scene.params;
    s.params.sample_dist = kSampleDists[static_cast<std::size_t>(d.uniform(1) * 4.0) % 4];
    s.params.image_factor = kImageFactors[static_cast<std::size_t>(d.uniform(2) * 3.0) % 3];
    s.params.ert = d.uniform(3) < 0.7;
    s.params.ess = d.uniform(4) < 0.7;
    s.params.shading = d.uniform(5) < 0.8;
    for (std::size_t n = 0; n < spec.nodes && made < rows; ++n, ++made) f(synthetic_record(spec, layout, n, frame, s));
  }
}

}  // namespace voltune::pcp
