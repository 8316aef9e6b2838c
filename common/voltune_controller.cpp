#include "common/voltune_controller.hpp"

#include <algorithm>
#include <cmath>

#include "common/statistics.hpp"

namespace voltune {

namespace {
constexpr std::size_t kRatioWindow = 9;  // frames the correction's median covers
}  // namespace

VoltuneController::VoltuneController(const ControllerOptions& options)
    : BudgetController(options), quality_(options.reference_sample_dist, options.toggles.size()) {}

std::vector<bool> VoltuneController::flipped(const RenderParams& p, const RenderParams& base) const {
  std::vector<bool> out;
  for (const auto& name : options_.toggles) {
    const ParamRow* row = find_param(name);
    out.push_back(toggle_state(*row, p) != toggle_state(*row, base));
  }
  return out;
}

std::vector<VoltuneController::Candidate> VoltuneController::candidates(const ControlRequest& request,
                                                                        bool& all_predicted) const {
  std::vector<Candidate> out;
  all_predicted = true;
  const std::size_t states = std::size_t{1} << options_.toggles.size();
  for (std::size_t mask = 0; mask < states; ++mask) {
    RenderParams p = request.base;
    std::vector<bool> flips(options_.toggles.size());
    for (std::size_t i = 0; i < options_.toggles.size(); ++i) {
      const ParamRow* row = find_param(options_.toggles[i]);
      flips[i] = ((mask >> i) & 1U) != 0;
      set_toggle(*row, p, toggle_state(*row, request.base) != flips[i]);
    }
    for (double s : options_.sample_dists) {
      for (double f : options_.image_factors) {
        p.sample_dist = s;
        p.image_factor = f;
        const auto t = request.predict ? request.predict(p) : std::nullopt;
        if (!t || !std::isfinite(*t)) {
          all_predicted = false;
          return out;
        }
        out.push_back({p, *t * correction_, quality_.loss(quality_.features(s, f, flips))});
      }
    }
  }
  return out;
}

void VoltuneController::learn(const WallFrame& frame, const RenderParams& base) {
  if (frame.mssim) {
    quality_.observe(quality_.features(frame.params.sample_dist, frame.params.image_factor,
                                       flipped(frame.params, base)),
                     *frame.mssim);
  }
  // The newest choice with these params was what this frame rendered.
  for (auto it = predicted_.rbegin(); it != predicted_.rend(); ++it) {
    if (!same_params(it->first, frame.params)) continue;
    if (it->second > 0.0 && frame.slowest_ms > 0.0) {
      ratios_.push_back(frame.slowest_ms / it->second);
      while (ratios_.size() > kRatioWindow) ratios_.pop_front();
      correction_ = std::clamp(median(std::vector<double>(ratios_.begin(), ratios_.end())), 0.5, 2.0);
    }
    break;
  }
}

RenderParams VoltuneController::choose(const ControlRequest& request) {
  const auto frame = take_new_frame();
  if (frame) learn(*frame, request.base);
  RenderParams chosen = pick(request, frame.has_value());
  if (request.predict) {
    if (const auto raw = request.predict(chosen)) {
      predicted_.emplace_back(chosen, *raw);
      while (predicted_.size() > 16) predicted_.pop_front();
    }
  }
  return chosen;
}

RenderParams VoltuneController::pick(const ControlRequest& request, bool new_frame) {
  bool all_predicted = false;
  const std::vector<Candidate> cands = candidates(request, all_predicted);
  if (!all_predicted || cands.empty()) return current_.value_or(request.base);
  const double budget = request.budget_ms;
  const Candidate* best = nullptr;
  const Candidate* fastest = &cands.front();
  for (const auto& c : cands) {
    if (c.predicted_ms < fastest->predicted_ms) fastest = &c;
    if (c.predicted_ms <= options_.target * budget && (best == nullptr || c.loss < best->loss)) best = &c;
  }
  if (best == nullptr) best = fastest;
  const auto& toggles = options_.toggles;
  const Candidate* cur = nullptr;
  if (current_) {
    const std::string label = control_label(*current_, toggles);
    for (const auto& c : cands) {
      if (control_label(c.params, toggles) == label) cur = &c;
    }
  }
  const auto switch_to = [&](const Candidate& c) {
    current_ = c.params;
    pending_.clear();
    pending_count_ = 0;
    return c.params;
  };
  // No choice yet, or the session's own params changed under it: at once.
  if (cur == nullptr) return switch_to(*best);
  if (cur->predicted_ms > options_.emergency * budget) return switch_to(*best);
  const bool in_band = cur->predicted_ms <= options_.keep_high * budget &&
                       (cur->predicted_ms >= options_.keep_low * budget || cur->loss <= best->loss);
  if (in_band) {
    // Finer only with room to spare: the best of the dead zone below the target.
    const Candidate* roomy = nullptr;
    for (const auto& c : cands) {
      if (c.predicted_ms <= options_.switch_up * budget && (roomy == nullptr || c.loss < roomy->loss)) roomy = &c;
    }
    if (roomy == nullptr || !(roomy->loss < cur->loss * (1.0 - options_.switch_gain))) {
      pending_.clear();
      pending_count_ = 0;
      return cur->params;
    }
    best = roomy;
  }
  const std::string best_label = control_label(best->params, toggles);
  if (best_label == control_label(cur->params, toggles)) {
    pending_.clear();
    pending_count_ = 0;
    return cur->params;
  }
  if (new_frame) {
    if (pending_ == best_label) {
      ++pending_count_;
    } else {
      pending_ = best_label;
      pending_count_ = 1;
    }
  }
  if (pending_count_ >= options_.confirm_frames) return switch_to(*best);
  return cur->params;
}

}  // namespace voltune
