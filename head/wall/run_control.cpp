#include "head/wall/run_control.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>

namespace voltune {

Result<std::unique_ptr<RunControl>> RunControl::create(const SessionScript& script, const WallConfig& wall,
                                                       std::optional<double> budget_override,
                                                       const std::string& controller_override) {
  if (budget_override) {
    if (auto s = check_budget_ms(*budget_override, "--budget-ms"); !s) return s.error();
  }
  std::string name = script.controller;
  if (!controller_override.empty()) {
    if (auto s = check_controller_name(controller_override, "--controller"); !s) return s.error();
    name = controller_override;
  }
  const std::optional<double> budget = budget_override ? budget_override : script.budget_ms;
  if (!budget && !script.controlled()) {
    if (!controller_override.empty()) return make_error("--controller " + name + ": needs a budget (budget_ms in the script or --budget-ms)");
    return std::unique_ptr<RunControl>();
  }
  ControllerOptions options;
  options.nodes = wall.nodes.size();
  options.toggles = script.controller_toggles;
  options.reference_sample_dist = script.reference_params.sample_dist;
  if (auto s = validate(options); !s) return s.error();
  auto controller = make_controller(*parse_controller_kind(name), options);
  return std::unique_ptr<RunControl>(new RunControl(wall, std::move(controller), budget, script.controller_toggles));
}

RunControl::RunControl(const WallConfig& wall, std::unique_ptr<BudgetController> controller,
                       std::optional<double> budget, std::vector<std::string> toggles)
    : wall_(wall), controller_(std::move(controller)), budget_(budget), toggles_(std::move(toggles)),
      all_(wall.nodes.size(), std::numeric_limits<std::size_t>::max()) {}

void RunControl::begin_step(std::size_t index, const SessionStep& step) {
  step_ = index;
  if (step.budget_ms) budget_ = step.budget_ms;
}

RenderParams RunControl::choose(const RenderParams& params, const WallSession& session) {
  if (!budget_) return params;
  // The slowest live node's predicted time; none until every live node has a model.
  const SlowestPredictor predict = [this, &session](const RenderParams& p) -> std::optional<double> {
    double slowest = 0.0;
    bool any = false;
    for (std::size_t i = 0; i < wall_.nodes.size(); ++i) {
      if (!session.nodes()[i].live) continue;
      const CostModel* model = session.cost_model(wall_.nodes[i].id);
      if (model == nullptr) return std::nullopt;
      const auto t = model->predict(p, tile_view(wall_, i));
      if (!t) return std::nullopt;
      slowest = std::max(slowest, t->ms);
      any = true;
    }
    return any ? std::optional<double>(slowest) : std::nullopt;
  };
  return controller_->choose({params, *budget_, predict});
}

void RunControl::frame_asked(std::uint64_t frame_id) {
  if (budget_) asked_[frame_id] = {*budget_, step_};
}

void RunControl::observe(const MetricRecord& record) {
  controller_->observe(record);
  all_.add(record);
}

std::vector<ControlledFrame> RunControl::frames_of(std::optional<std::size_t> step) const {
  std::vector<ControlledFrame> out;
  for (const auto& f : all_.complete_frames()) {
    const auto it = asked_.find(f.frame_id);
    if (it == asked_.end() || (step && it->second.step != *step)) continue;
    out.push_back({f, it->second.budget_ms});
  }
  return out;
}

namespace {

nlohmann::json summary_of(const ControlSummary& s, const std::vector<ControlledFrame>& frames) {
  nlohmann::json budgets = nlohmann::json::array();
  for (const auto& f : frames) {
    if (budgets.empty() || budgets.back() != f.budget_ms) budgets.push_back(f.budget_ms);
  }
  return {{"frames", s.frames},
          {"budget_ms", budgets},
          {"within_15pct", s.within_15},
          {"over_15pct", s.over_15},
          {"under_15pct", s.under_15},
          {"mean_mssim", s.mean_mssim ? nlohmann::json(*s.mean_mssim) : nlohmann::json(nullptr)},
          {"mssim_frames", s.mssim_frames},
          {"switches", s.switches}};
}

}  // namespace

nlohmann::json RunControl::step_json(std::size_t index) const {
  const auto frames = frames_of(index);
  if (frames.empty()) return nullptr;
  return summary_of(summarize_control(frames, toggles_), frames);
}

nlohmann::json RunControl::summary_json() const {
  const auto frames = frames_of(std::nullopt);
  nlohmann::json j = summary_of(summarize_control(frames, toggles_), frames);
  j["controller"] = std::string(to_string(controller_->kind()));
  j["controller_toggles"] = toggles_;
  j["frames_asked"] = asked_.size();  // frames with a record missing are left out of the rest
  j["time"] = "slowest node's time_ms (frame_ms without GPU timestamps)";
  return j;
}

std::string RunControl::summary_line() const {
  const auto frames = frames_of(std::nullopt);
  const ControlSummary s = summarize_control(frames, toggles_);
  char mssim[32] = "n/a";
  if (s.mean_mssim) std::snprintf(mssim, sizeof mssim, "%.5f", *s.mean_mssim);
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "controller %s: %zu frames, %.1f %% within ±15 %% of the budget (%.1f %% over, %.1f %% under), "
                "mean MS-SSIM %s over %zu frames, %zu switches",
                std::string(to_string(controller_->kind())).c_str(), s.frames, 100.0 * s.within_15,
                100.0 * s.over_15, 100.0 * s.under_15, mssim, s.mssim_frames, s.switches);
  return buf;
}

}  // namespace voltune
