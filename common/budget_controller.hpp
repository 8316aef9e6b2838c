#pragma once
// Frame-budget controllers (issue 15, item 2): each frame they choose the
// setting of the next frame from the records of the frames before, so the
// slowest node holds a time budget. Three in one harness:
//
//   voltune  the best expected quality among a grid of settings whose time,
//            predicted per node by the cost model, fits the budget on the
//            slowest node; with hysteresis (voltune_controller.cpp)
//   vtk      VTK's AutoAdjustSampleDistances rule (baseline_controllers.cpp)
//   dfr      Equalizer's dynamic frame resolution rule (baseline_controllers.cpp)
//
// A plain class fed by records (observe) and asked once per frame (choose),
// so `voltune-head run` and a GUI "hold budget" toggle drive it the same way.
// Pure C++ (no ZeroMQ, no Vulkan), deterministic: no clock is read.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/metric_record.hpp"
#include "common/render_params.hpp"
#include "common/result.hpp"

namespace voltune {

enum class ControllerKind { Voltune, Vtk, Dfr };
inline constexpr std::array<std::string_view, 3> kControllerNames{"voltune", "vtk", "dfr"};
inline std::string_view to_string(ControllerKind k) { return kControllerNames[static_cast<std::size_t>(k)]; }
inline std::optional<ControllerKind> parse_controller_kind(std::string_view name) {
  for (std::size_t i = 0; i < kControllerNames.size(); ++i) {
    if (kControllerNames[i] == name) return static_cast<ControllerKind>(i);
  }
  return std::nullopt;
}

// One wall frame as the controllers see it: the records of one frame id.
struct WallFrame {
  std::uint64_t frame_id = 0;
  RenderParams params;          // what it rendered with (its first record's)
  double slowest_ms = 0.0;      // max over the nodes of time_ms (frame_ms without timestamps)
  std::optional<double> mssim;  // area-weighted over the tiles that measured one
  std::size_t records = 0;
};

// Groups records by frame id into wall frames; a frame is complete when
// `nodes` records of it arrived, or as many as expect() said were asked (the
// live nodes of that frame: a node down must not leave every frame
// incomplete). Keeps the last `keep` frame ids.
class WallFrameTracker {
 public:
  explicit WallFrameTracker(std::size_t nodes, std::size_t keep = 64) : nodes_(nodes), keep_(keep) {}
  void add(const MetricRecord& record);
  // The frame was asked of `asked` nodes (at least 1).
  void expect(std::uint64_t frame_id, std::size_t asked);
  // The newest complete frame, nullopt before the first.
  std::optional<WallFrame> newest_complete() const;
  // Every complete frame kept, oldest first.
  std::vector<WallFrame> complete_frames() const;
  std::size_t nodes() const { return nodes_; }

 private:
  struct Partial {
    WallFrame frame;
    double mssim_sum = 0.0, mssim_area = 0.0;
    std::size_t expected = 0;  // 0: all `nodes_`
  };
  bool complete(const Partial& p) const { return p.frame.records >= (p.expected > 0 ? p.expected : nodes_); }
  std::size_t nodes_, keep_;
  std::map<std::uint64_t, Partial> frames_;
};

// The time a setting would take on the slowest node; nullopt when some node
// has no prediction yet.
using SlowestPredictor = std::function<std::optional<double>(const RenderParams&)>;

struct ControlRequest {
  RenderParams base;         // the session's params: what the controller does not set, and the baselines' full quality
  double budget_ms = 0.0;    // > 0
  SlowestPredictor predict;  // the voltune controller's cost; the baselines ignore it
};

struct ControllerOptions {
  std::size_t nodes = 1;  // records per wall frame
  // The voltune controller's candidates: this grid times every state of the toggles.
  std::vector<double> sample_dists{0.5, 0.625, 0.75, 0.875, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0, 3.5, 4.0};
  std::vector<double> image_factors{1.0, 1.125, 1.25, 1.375, 1.5, 1.75, 2.0, 2.25, 2.5, 3.0, 3.5, 4.0};
  std::vector<std::string> toggles;  // toggle names of the render-parameter table (--toggle names)
  double reference_sample_dist = 0.5;  // what the reference renders with (the quality model's zero)
  // Hysteresis (voltune): aim at target x budget; keep the current setting
  // while its predicted time is within [keep_low, keep_high] x budget, unless
  // a candidate predicted within switch_up x budget (a dead zone below the
  // target) lowers the expected loss by switch_gain (relative). A switch must
  // be the choice on confirm_frames new frames in a row, unless the current
  // setting is predicted over emergency x budget.
  double target = 0.97, keep_low = 0.8, keep_high = 1.1, switch_up = 0.9, switch_gain = 0.2, emergency = 1.3;
  std::size_t confirm_frames = 2;
  // The baselines' imageFactor ceiling (VTK's MaximumImageSampleDistance is 10;
  // Equalizer's floor of 128 pixels would stop a 240-px tile at 1.9).
  double max_image_factor = 8.0;
  double dfr_damping = 0.5;  // Equalizer's default
};

// The sweepable knobs of a setting that the controllers move, in a line
// ("sd=1.5 f=2 -ert"): what a switch changes.
std::string control_label(const RenderParams& p, std::span<const std::string> toggles);

class BudgetController {
 public:
  explicit BudgetController(const ControllerOptions& options) : options_(options), frames_(options.nodes) {}
  virtual ~BudgetController() = default;
  virtual ControllerKind kind() const = 0;
  // Every record the wall sends, of any node, in any order.
  virtual void observe(const MetricRecord& record) { frames_.add(record); }
  // How many nodes a frame was asked of (before its records come).
  void expect(std::uint64_t frame_id, std::size_t asked) { frames_.expect(frame_id, asked); }
  // The setting of the next frame: request.base with the controller's knobs.
  virtual RenderParams choose(const ControlRequest& request) = 0;
  const ControllerOptions& options() const { return options_; }

 protected:
  // The newest complete frame not yet handed out by this call.
  std::optional<WallFrame> take_new_frame();
  ControllerOptions options_;
  WallFrameTracker frames_;

 private:
  std::uint64_t last_taken_ = 0;
};

// Checks the options (grid values in the table's ranges, known toggle names,
// fractions in order); the message names the option.
Status validate(const ControllerOptions& options);
std::unique_ptr<BudgetController> make_controller(ControllerKind kind, const ControllerOptions& options);

// What the run summary reports per controller.
struct ControlledFrame {
  WallFrame frame;
  double budget_ms = 0.0;
};
struct ControlSummary {
  std::size_t frames = 0;
  double within_15 = 0.0;            // fraction with |slowest - budget| <= 0.15 budget
  double over_15 = 0.0, under_15 = 0.0;
  std::optional<double> mean_mssim;  // over the frames that have one
  std::size_t mssim_frames = 0;
  std::size_t switches = 0;          // frames whose control_label differs from the frame before
};
ControlSummary summarize_control(std::span<const ControlledFrame> frames, std::span<const std::string> toggles);

}  // namespace voltune
