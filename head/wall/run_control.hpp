#pragma once
// The live frame-budget controller of a `voltune-head run` (issue 15.2):
// the script's (or --budget-ms's) budget per step, the controller it names,
// the predictions it gets from the session's per-node cost models, and what
// the summary reports per step and overall: frames within ±15 % of the
// budget, mean MS-SSIM, setting switches (common/budget_controller.hpp).
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "common/budget_controller.hpp"
#include "common/wall_config.hpp"
#include "head/wall/session.hpp"
#include "head/wall/session_script.hpp"

namespace voltune {

// The stride of a rest's next pass (RunControl::plan): from the slowest
// node's times of the passes measured at the current stride (oldest first),
// the passes asked at it, and whether the rest already went finer. Finer when
// the median of the last three passes is over 1.15 x the budget or the last
// over twice it (the new stride's pass scaled to 0.9 x the budget by its
// rays); coarser by one in a stride's first three passes, unless the rest
// went finer before, when the last pass scaled by the rays fits 0.9 x the
// budget; else the same stride.
std::uint32_t next_refine_stride(std::uint32_t stride, const std::vector<double>& stride_ms, std::uint32_t since_switch,
                                 bool went_finer, double budget_ms);

class RunControl {
 public:
  // nullptr when no step has a budget; an error naming the field or flag
  // for a bad budget or controller. budget_override / controller_override:
  // --budget-ms (replaces the script's top-level budget) and --controller.
  static Result<std::unique_ptr<RunControl>> create(const SessionScript& script, const WallConfig& wall,
                                                    std::optional<double> budget_override,
                                                    const std::string& controller_override);

  // At the start of step `index`: the step's budget, if it sets one.
  void begin_step(std::size_t index, const SessionStep& step);
  bool active() const { return budget_.has_value(); }
  // The params of the next frame: `params` with the controller's setting
  // while a budget holds, `params` itself otherwise.
  RenderParams choose(const RenderParams& params, const WallSession& session);
  // Refinement at rest (issue 15.3, common/refinement.hpp): while a budget
  // holds and the user's params, camera and transfer function stay as they
  // were for the frame before, each frame is a refinement pass of the
  // reference params instead of a controlled frame; any change drops back to
  // the controller's setting at once. A rest starts with the smallest stride
  // whose pass is expected within 0.9 x the budget on the slowest node (from
  // the nodes' reference render times, else the cost models); passes over
  // 1.15 x the budget (the median of three, or one over twice it) make it
  // finer, one well within it early in a stride coarser (never after going
  // finer; the pixels done stay the reference's either way).
  void set_refine(bool on) { refine_enabled_ = on; }
  struct FramePlan {
    RenderParams params;                         // the state's params for the frame
    std::optional<protocol::RefinePass> refine;  // a refinement pass, or a frame of params
    bool refined = false;                        // every pass of this rest was asked before
  };
  FramePlan plan(const RenderParams& params, const Camera& camera, const TransferFunction& tf,
                 const RenderParams& reference, const WallSession& session);
  // The frame just asked (after choose or plan): counted under the current budget.
  // The next frame was asked of `asked` nodes (the live ones).
  void frame_asked(std::uint64_t frame_id, std::size_t asked);
  // The frame's outcome arrived (every node done): when, for the refinement's times.
  void frame_done(std::uint64_t frame_id);
  void observe(const MetricRecord& record);
  // The refinement summary: per rest, stride, passes, passes within the
  // budget, MS-SSIM after each pass, the time from the rest's start to
  // MS-SSIM >= 0.99, >= 0.999 and to the last pass; null without a rest.
  nlohmann::json refine_json() const;
  std::string refine_line() const;  // empty without a rest

  nlohmann::json step_json(std::size_t index) const;  // null for a step without budget
  nlohmann::json summary_json() const;
  std::string summary_line() const;
  ControllerKind kind() const { return controller_->kind(); }

 private:
  RunControl(const WallConfig& wall, std::unique_ptr<BudgetController> controller, std::optional<double> budget,
             std::vector<std::string> toggles);
  std::vector<ControlledFrame> frames_of(std::optional<std::size_t> step) const;

  const WallConfig& wall_;
  std::unique_ptr<BudgetController> controller_;
  std::optional<double> budget_;
  std::vector<std::string> toggles_;
  std::size_t step_ = 0;
  struct Asked {
    double budget_ms;
    std::size_t step;
  };
  std::map<std::uint64_t, Asked> asked_;  // controlled frames
  WallFrameTracker all_;                  // every record, for the summary

  using Clock = std::chrono::steady_clock;
  bool refine_enabled_ = false;
  struct Rest {
    Clock::time_point start;       // when its first pass was asked
    std::uint32_t first_stride = 1;
    std::uint32_t stride = 1;      // the current one (next_refine_stride changes it)
    std::optional<std::uint64_t> frame_before;  // the controlled frame it refines
    std::vector<std::uint64_t> frames;           // its passes, in order
    std::vector<protocol::RefinePass> passes;    // ... and what each one was
    std::uint32_t since_switch = 0;              // passes asked at the current stride
    std::vector<double> stride_ms;               // the slowest node's time of each measured pass at it
    bool went_finer = false;                     // no way back to coarser after that (no oscillation)
    std::optional<std::uint64_t> reference_frame;  // the pass after which every pixel is the reference's
    double budget_ms = 0.0;
  };
  // The stride of a new rest: from the nodes' measured reference time (and
  // the cost of a lattice ray against a reference ray, learned from passes),
  // else from the cost models, else the finest.
  std::uint32_t first_stride(const RenderParams& reference, const WallSession& session) const;
  std::map<std::string, double> reference_ms_;  // node -> its latest record's reference render time
  double lattice_cost_ = 1.5;                   // pass time x stride^2 / reference time (learned)
  std::vector<Rest> rests_;
  std::optional<protocol::RefinePass> pass_;  // the last pass asked while resting
  bool pending_is_pass_ = false;             // set by plan, taken by frame_asked
  struct Wanted {
    nlohmann::json params, camera, tf;
    bool operator==(const Wanted&) const = default;
  };
  std::optional<Wanted> last_wanted_;
  std::optional<std::uint64_t> last_controlled_frame_;
  RenderParams last_chosen_;
  std::map<std::uint64_t, Clock::time_point> done_at_;
  struct PassOf {
    std::size_t rest, index;  // rests_[rest].frames[index] is the frame
  };
  std::map<std::uint64_t, PassOf> pass_rest_;
};

}  // namespace voltune
