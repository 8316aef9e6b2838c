#pragma once
// The side panel's frame-budget section (issue 15): "hold budget" (the live
// controller on the wall thread), "refine at rest" and "tune to budget" (the
// tuner on the current view), the state each shows, and their script actions.
// The wall link does the work; this keeps what the widgets show.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "common/render_params.hpp"
#include "head/gui/wall_link.hpp"

namespace voltune::gui {

class BudgetPanel {
 public:
  // Draws the widgets (inside an open side-panel window). A problem goes to `status`.
  void draw(WallLink& link, std::string& status);
  // The same as the widgets, for script actions.
  void hold(WallLink& link, std::optional<double> budget_ms, std::string& status);
  void set_refine_at_rest(WallLink& link, bool on);
  void start_tune(WallLink& link, double budget_ms);
  // After each link update: a tune that finished since the last call gives
  // its choice when it found one (the caller makes it the user's params);
  // `status` says what came of it.
  std::optional<RenderParams> take_tune_choice(const WallLink& link, std::string& status);
  // hold_budget, refine_at_rest and tune, for --stats.
  void add_stats(const WallLink& link, nlohmann::json& stats) const;

 private:
  void tune_widgets(WallLink& link);
  bool holding_ = false;
  bool refine_at_rest_ = true;  // the link starts with it on
  float budget_ms_ = 100.0f;    // the slowest node's time_ms to hold or tune for
  std::uint64_t tunes_taken_ = 0;
};

}  // namespace voltune::gui
