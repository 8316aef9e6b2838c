#pragma once
// The bounded history behind the parallel-coordinates plot: the newest N
// frames of each node, with every axis value extracted once when the record
// arrives, and the lines drawn from it, per node or aggregated over the wall.
//
// Refinement passes (records with a refine_pass) are kept apart from the
// frames the user's settings made, each kind with its own N per node: a wall
// that refines at rest sends a pass a frame, and in one history they would
// push the user's own setting out of the plot.
#include <cstddef>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "common/metric_record.hpp"
#include "common/render_params.hpp"
#include "head/pcp/axes.hpp"

namespace voltune::pcp {

inline constexpr std::size_t kNoNode = std::numeric_limits<std::size_t>::max();
inline constexpr std::size_t kDefaultHistoryFrames = 20;

// One record, reduced to what the plot needs.
struct HistoryEntry {
  std::size_t node = 0;           // index in the model's node order
  std::uint64_t frame_id = 0;
  AxisValues values{};            // NaN where absent
  RenderParams params;
  double ert_rays = kMissing;     // for recomputing ert_percent over the wall
  std::uint64_t tile_pixels = 0;  // record.view.tile width * height; 0 = unknown
  // Quality absent because the reference of this frame's TF is still being
  // rendered (the record's reference_pending): the plot says so, not NaN.
  bool reference_pending = false;
};
HistoryEntry make_entry(const MetricRecord& record, std::size_t node_index);

// One poly-line: a node's frame, or a frame of the whole wall.
struct PcpLine {
  std::size_t node = kNoNode;  // kNoNode for a wall (global) line
  std::uint64_t frame_id = 0;
  AxisValues values{};
  RenderParams params;          // a wall line: those of its first node (in node order)
  bool mixed = false;           // a wall line whose nodes' parameters disagreed
  std::size_t node_count = 1;   // records it combines
  bool refinement = false;      // a refinement pass at rest, not a frame of the user's settings
};

// Whether an entry is a refinement pass (its refine_pass axis has a value).
bool is_refinement(const HistoryEntry& entry);

// The wall line of one frame from its nodes' entries (same frame_id, given in
// node order, at least one):
//   time_ms, frame_ms: max (the slowest node sets the wall's frame time);
//   samples, non_empty, rays, td, iterations: sums;
//   ert_percent: 100 * sum(ert_rays) / sum(rays) when every entry has both
//     (0 when no rays), else the mean of those that have it;
//   psnr: from the pooled mean squared error, mse_i = 255^2 / 10^(psnr_i / 10),
//     weighted by tile pixels when every tile's size is known, else equally;
//     +inf only when every tile is +inf;
//   mssim, ssim: mean weighted the same way (area-weighted);
//   util: mean; frame: the frame id; node: absent (Missing band);
//   parameters: the first entry's, `mixed` when any entry differs.
// A metric absent from some entries is combined over those that have it, and
// absent when none has it.
PcpLine aggregate_frame(std::span<const HistoryEntry* const> entries);

enum class AddOutcome { Inserted, Replaced, DroppedOld };

class PcpHistory {
 public:
  explicit PcpHistory(std::size_t frames = kDefaultHistoryFrames);

  // Keeps the `frames()` entries with the largest frame ids per node, the
  // refinement passes and the other frames counted apart. An entry older than
  // all of a full node's entries of its kind is dropped (counted); one with a
  // frame id the node already has replaces it (counted).
  AddOutcome add(const HistoryEntry& entry);
  // n >= 1 (0 is taken as 1); shrinking drops each node's oldest entries.
  void set_frames(std::size_t n);
  std::size_t frames() const { return frames_; }
  // Empties the history and resets the counters.
  void clear();

  std::uint64_t dropped_old() const { return dropped_old_; }
  std::uint64_t replaced() const { return replaced_; }
  std::size_t size() const;  // entries over all nodes, refinement passes included
  std::size_t refinement_size() const;  // the refinement passes among them
  // Entries of one node that are not refinement passes, oldest first (empty
  // for a node without any): what the user's settings rendered.
  std::span<const HistoryEntry> node_entries(std::size_t node) const;
  // The refinement passes of one node, oldest first.
  std::span<const HistoryEntry> refinement_entries(std::size_t node) const;
  // Nodes whose newest entry waits for its reference (reference_pending).
  std::size_t reference_pending_nodes() const;
  std::size_t node_slots() const { return std::max(nodes_.size(), refine_.size()); }

  // One line per entry, by frame id then node (so newer lines draw on top);
  // with `with_refinement`, the refinement passes' lines come first, so the
  // user's frames draw over them.
  std::vector<PcpLine> per_node_lines(bool with_refinement = false) const;
  // The same into `out`, reusing its memory (1e5 lines are ~40 MB).
  void per_node_lines_into(std::vector<PcpLine>& out, bool with_refinement = false) const;
  // One line per frame for the newest `frames()` frame ids, oldest first
  // (with `with_refinement`, the passes' newest `frames()` before them).
  std::vector<PcpLine> global_lines(bool with_refinement = false) const;

  // Renumbers the nodes: entries of node i become node new_index[i].
  void renumber_nodes(std::span<const std::size_t> new_index);

 private:
  std::size_t frames_;
  using PerNode = std::vector<std::vector<HistoryEntry>>;  // per node, sorted by frame_id
  AddOutcome add_to(PerNode& lists, const HistoryEntry& entry);
  PerNode nodes_;   // the frames of the user's settings
  PerNode refine_;  // refinement passes at rest
  std::uint64_t dropped_old_ = 0;
  std::uint64_t replaced_ = 0;
};

}  // namespace voltune::pcp
