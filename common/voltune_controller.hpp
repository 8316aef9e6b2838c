#pragma once
// The voltune controller: each frame, among the candidate settings (the
// options' sampleDist x imageFactor grid times every state of the
// controlled toggles), the one of least expected loss (common/quality_model)
// whose time on the slowest node, predicted by the per-node cost models and
// corrected by how far those predictions missed on recent frames, fits
// target x budget. Hysteresis (ControllerOptions): the current setting stays
// while its predicted time is within [keep_low, keep_high] x budget, unless a
// candidate that fits switch_up x budget is better by switch_gain; a switch
// has to win confirm_frames new frames in a row, unless the current setting
// is predicted over emergency x budget. Before any prediction exists the session's own params render.
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "common/budget_controller.hpp"
#include "common/quality_model.hpp"

namespace voltune {

class VoltuneController final : public BudgetController {
 public:
  explicit VoltuneController(const ControllerOptions& options);
  ControllerKind kind() const override { return ControllerKind::Voltune; }
  RenderParams choose(const ControlRequest& request) override;

  // measured / predicted slowest time over the last frames (median), the
  // factor every prediction is multiplied by.
  double correction() const { return correction_; }
  const QualityModel& quality() const { return quality_; }

 private:
  struct Candidate {
    RenderParams params;
    double predicted_ms = 0.0;  // corrected
    double loss = 0.0;
  };
  std::vector<bool> flipped(const RenderParams& p, const RenderParams& base) const;
  std::vector<Candidate> candidates(const ControlRequest& request, bool& all_predicted) const;
  void learn(const WallFrame& frame, const RenderParams& base);
  RenderParams pick(const ControlRequest& request, bool new_frame);

  QualityModel quality_;
  std::optional<RenderParams> current_;  // the last choice
  std::string pending_;                  // the switch waiting for confirmation (its label)
  std::size_t pending_count_ = 0;
  // Raw predictions of recent choices, to compare with what they measured.
  std::deque<std::pair<RenderParams, double>> predicted_;
  std::deque<double> ratios_;            // measured / raw predicted, newest last
  double correction_ = 1.0;
};

}  // namespace voltune
