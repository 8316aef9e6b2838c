#pragma once
// A synthetic wall's records, for tests, the demo and the plot's benchmark:
// N nodes in a grid of tiles, each frame's record made from the ray caster's
// measured costs (docs/performance.md: the jet's "all" variant on lavapipe,
// ~17 ns per shaded sample, 12 ns unshaded, ~74 samples per covered ray at
// sampleDist 0.5; ERT off 1.19x the samples, ESS off 1.15x the time),
// scaled by each tile's share of the volume (a bump around the wall's
// centre), with per-node and per-frame noise and a few slow nodes.
//
// Deterministic: a record depends only on (seed, node, frame, params), not
// on the order records are made in, so a test can recompute any of them.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/camera.hpp"
#include "common/metric_record.hpp"
#include "common/render_params.hpp"

namespace voltune::pcp {

inline constexpr std::size_t kMaxSyntheticNodes = 400;

struct SyntheticSpec {
  std::size_t nodes = 100;           // 1..kMaxSyntheticNodes
  std::uint64_t seed = 1;
  // Slow nodes planted (their time x slow_factor, +-10 %); default: one per
  // 33 nodes, at least one when there are 3 nodes or more.
  std::size_t slow_nodes = static_cast<std::size_t>(-1);
  double slow_factor = 2.5;
  std::uint32_t tile_width = 240, tile_height = 135;  // ~40 ms a frame: a wall of ~10 fps
};

// The number of slow nodes the spec plants (resolves the default).
std::size_t slow_node_count(const SyntheticSpec& spec);
// Which nodes are slow: slow_node_count() distinct indices, ascending, drawn from the seed.
std::vector<std::size_t> synthetic_slow_nodes(const SyntheticSpec& spec);
// "n000", "n001", ... (three digits).
std::string synthetic_node_id(std::size_t node);

// The tiles: ceil(sqrt(N)) columns of tile_width, rows of tile_height; the
// last row's tiles share the wall's width, so the tiles cover it exactly.
struct SyntheticLayout {
  std::uint32_t wall_width = 0, wall_height = 0;
  std::vector<PixelRect> tiles;  // one per node
};
SyntheticLayout synthetic_layout(const SyntheticSpec& spec);

// What a record of the synthetic wall describes besides its node and frame.
struct SyntheticScene {
  std::string volume = "jet:360x160x160";
  std::string transfer_function = "jet";
  Camera camera;
  RenderParams params;
};

// The record node `node` renders frame `frame_id` with. Every field the head
// checks is consistent (tile, low-resolution grid, counters within bounds).
MetricRecord synthetic_record(const SyntheticSpec& spec, const SyntheticLayout& layout, std::size_t node,
                              std::uint64_t frame_id, const SyntheticScene& scene);

// The share of a tile the volume covers, in [0.02, 1] (for tile colours).
double synthetic_coverage(const SyntheticLayout& layout, std::size_t node);

// A long session's (or sweep's) records: `rows` records, frame after frame of
// every node (frame ids 1, 2, ...), the parameters varying like a sweep
// (sampleDist 0.25..2, imageFactor 1..4, ert / ess / shading toggles).
void for_each_session_record(const SyntheticSpec& spec, std::size_t rows, const SyntheticScene& scene,
                             const std::function<void(const MetricRecord&)>& f);

}  // namespace voltune::pcp
