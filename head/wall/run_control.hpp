#pragma once
// The live frame-budget controller of a `voltune-head run` (issue 15.2):
// the script's (or --budget-ms's) budget per step, the controller it names,
// the predictions it gets from the session's per-node cost models, and what
// the summary reports per step and overall: frames within ±15 % of the
// budget, mean MS-SSIM, setting switches (common/budget_controller.hpp).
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
  // The frame just asked (after choose): counted under the current budget.
  void frame_asked(std::uint64_t frame_id);
  void observe(const MetricRecord& record);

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
};

}  // namespace voltune
