#include "head/wall/run_control.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include "common/statistics.hpp"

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
  auto control = std::unique_ptr<RunControl>(new RunControl(wall, std::move(controller), budget, script.controller_toggles));
  control->set_refine(script.refine_at_rest);
  return control;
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

std::uint32_t next_refine_stride(std::uint32_t s, const std::vector<double>& t, std::uint32_t since_switch,
                                 bool went_finer, double budget_ms) {
  if (t.empty()) return s;
  const bool over = (t.size() >= 3 && median(std::vector<double>(t.end() - 3, t.end())) > 1.15 * budget_ms) ||
                    t.back() > 2.0 * budget_ms;
  if (over && s < protocol::kMaxRefineStride) {
    const auto f = static_cast<std::uint32_t>(std::ceil(s * std::sqrt(t.back() / (0.9 * budget_ms)) - 1e-9));
    return std::clamp(f, s + 1, protocol::kMaxRefineStride);
  }
  const bool roomy = !went_finer && s > 1 && since_switch <= 2 &&
                     t.back() * (s * s) / static_cast<double>((s - 1) * (s - 1)) <= 0.9 * budget_ms;
  return roomy ? s - 1 : s;
}

RunControl::FramePlan RunControl::plan(const RenderParams& params, const Camera& camera, const TransferFunction& tf,
                                       const RenderParams& reference, const WallSession& session) {
  const Wanted wanted{params.to_json(), camera.to_json(), tf.to_json()};
  const bool at_rest = last_wanted_ && *last_wanted_ == wanted && last_controlled_frame_.has_value();
  last_wanted_ = wanted;
  pending_is_pass_ = false;
  // Refinement renders the reference's rays; an image factor other than 1
  // has no lattice of them.
  if (!budget_ || !refine_enabled_ || !at_rest || reference.image_factor != 1.0) {
    pass_.reset();
    last_chosen_ = choose(params, session);
    return {last_chosen_, std::nullopt, false};
  }
  FramePlan out{last_chosen_, std::nullopt, false};
  if (!pass_) {
    const std::uint32_t stride = first_stride(reference, session);
    Rest rest;
    rest.start = Clock::now();
    rest.first_stride = rest.stride = stride;
    rest.frame_before = last_controlled_frame_;
    rest.budget_ms = *budget_;
    rests_.push_back(std::move(rest));
    pass_ = protocol::RefinePass{0, stride};
  } else {
    Rest& rest = rests_.back();
    const std::uint32_t passes = pass_->stride * pass_->stride;
    const auto newest = all_.newest_complete();
    // Passes over the budget (the median of the last three at this stride,
    // or one over twice the budget): a finer lattice. Early in the first
    // stride, a pass well within it: a coarser one (fewer, larger passes; the
    // time scaled by the rays is an overestimate). One slow frame of a noisy
    // machine must not restart the lattices, so never on one pass alone.
    const bool measured = !rest.reference_frame && newest && !rest.frames.empty() && newest->frame_id == rest.frames.back();
    if (measured) rest.stride_ms.push_back(newest->slowest_ms);
    const std::uint32_t next =
        measured ? next_refine_stride(pass_->stride, rest.stride_ms, rest.since_switch, rest.went_finer, rest.budget_ms)
                 : pass_->stride;
    if (next != pass_->stride) {
      rest.went_finer = rest.went_finer || next > pass_->stride;
      rest.stride = next;
      rest.since_switch = 0;
      rest.stride_ms.clear();
      pass_ = protocol::RefinePass{0, next};
    } else {
      out.refined = rest.reference_frame.has_value();
      pass_->pass = (pass_->pass + 1) % passes;  // after the last, again from the first: the image stays the reference
    }
  }
  out.refine = pass_;
  pending_is_pass_ = true;
  return out;
}

std::uint32_t RunControl::first_stride(const RenderParams& reference, const WallSession& session) const {
  const double target = 0.9 * *budget_;
  const auto smallest = [&](const std::function<std::optional<double>(std::uint32_t)>& pass_ms) {
    for (std::uint32_t s = 1; s <= protocol::kMaxRefineStride; ++s) {
      const auto t = pass_ms(s);
      if (!t) return std::optional<std::uint32_t>();
      if (*t <= target) return std::optional<std::uint32_t>(s);
    }
    return std::optional<std::uint32_t>(protocol::kMaxRefineStride);
  };
  // Measured: the slowest live node's reference render, a pass 1/s^2 of its rays.
  std::optional<double> slowest_reference;
  bool every_node = true;
  for (std::size_t i = 0; i < wall_.nodes.size(); ++i) {
    if (!session.nodes()[i].live) continue;
    const auto it = reference_ms_.find(wall_.nodes[i].id);
    if (it == reference_ms_.end()) every_node = false;
    else slowest_reference = std::max(slowest_reference.value_or(0.0), it->second);
  }
  if (every_node && slowest_reference) {
    return *smallest([&](std::uint32_t s) { return std::optional<double>(lattice_cost_ * *slowest_reference / (s * s)); });
  }
  // Predicted: the reference params at imageFactor s on the slowest node.
  const auto predicted = smallest([&](std::uint32_t s) -> std::optional<double> {
    RenderParams p = reference;
    p.image_factor = s;
    double slowest = 0.0;
    for (std::size_t i = 0; i < wall_.nodes.size(); ++i) {
      if (!session.nodes()[i].live) continue;
      const CostModel* model = session.cost_model(wall_.nodes[i].id);
      const auto t = model != nullptr ? model->predict(p, tile_view(wall_, i)) : std::nullopt;
      if (!t) return std::nullopt;
      slowest = std::max(slowest, t->ms);
    }
    return slowest;
  });
  return predicted.value_or(protocol::kMaxRefineStride);
}

void RunControl::frame_asked(std::uint64_t frame_id, std::size_t asked) {
  all_.expect(frame_id, asked);
  controller_->expect(frame_id, asked);
  if (pending_is_pass_) {
    Rest& rest = rests_.back();
    rest.frames.push_back(frame_id);
    rest.passes.push_back(*pass_);
    if (++rest.since_switch == rest.stride * rest.stride && !rest.reference_frame) rest.reference_frame = frame_id;
    pass_rest_[frame_id] = {rests_.size() - 1, rest.frames.size() - 1};
    pending_is_pass_ = false;
    return;
  }
  if (budget_) {
    asked_[frame_id] = {*budget_, step_};
    last_controlled_frame_ = frame_id;
  }
}

void RunControl::frame_done(std::uint64_t frame_id) {
  if (pass_rest_.count(frame_id) != 0) done_at_[frame_id] = Clock::now();
}

void RunControl::observe(const MetricRecord& record) {
  // A pass's record describes the accumulated tile, not a setting the
  // controller could choose: it must not learn from it.
  if (!record.refine_pass) controller_->observe(record);
  if (record.reference_ms) reference_ms_[record.node] = *record.reference_ms;
  all_.add(record);
  // What a lattice ray costs against a reference ray: a pass's slowest node
  // against the slowest reference render, for the next rest's stride.
  const auto it = pass_rest_.find(record.frame_id);
  if (it == pass_rest_.end()) return;
  const auto f = all_.newest_complete();
  if (!f || f->frame_id != record.frame_id) return;  // not the record that completes the pass
  double slowest_reference = 0.0;
  for (const auto& [node, ms] : reference_ms_) slowest_reference = std::max(slowest_reference, ms);
  const std::uint32_t s = rests_[it->second.rest].passes[it->second.index].stride;
  if (slowest_reference > 0.0) {
    lattice_cost_ = std::clamp(0.5 * lattice_cost_ + 0.5 * f->slowest_ms * s * s / slowest_reference, 0.25, 16.0);
  }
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

nlohmann::json RunControl::refine_json() const {
  if (rests_.empty()) return nullptr;
  std::map<std::uint64_t, WallFrame> frames;
  for (const auto& f : all_.complete_frames()) frames[f.frame_id] = f;
  nlohmann::json out = nlohmann::json::array();
  for (const Rest& rest : rests_) {
    nlohmann::json passes = nlohmann::json::array();
    std::size_t within = 0, measured = 0;
    std::optional<double> to_099, to_0999, to_last;
    const std::size_t total = std::size_t{rest.stride} * rest.stride;  // of the last stride
    for (std::size_t k = 0; k < rest.frames.size(); ++k) {
      const std::uint64_t id = rest.frames[k];
      const auto f = frames.find(id);
      const auto done = done_at_.find(id);
      const std::optional<double> since =
          done != done_at_.end()
              ? std::optional<double>(std::chrono::duration<double, std::milli>(done->second - rest.start).count())
              : std::nullopt;
      nlohmann::json pass = {{"frame_id", id}, {"pass", rest.passes[k].pass}, {"stride", rest.passes[k].stride},
                             {"ms_since_rest", since ? nlohmann::json(*since) : nlohmann::json(nullptr)}};
      if (f != frames.end()) {
        ++measured;
        if (f->second.slowest_ms <= 1.15 * rest.budget_ms) ++within;
        pass["slowest_ms"] = f->second.slowest_ms;
        pass["mssim"] = f->second.mssim ? nlohmann::json(*f->second.mssim) : nlohmann::json(nullptr);
        if (since && f->second.mssim) {
          if (*f->second.mssim >= 0.99 && !to_099) to_099 = since;
          if (*f->second.mssim >= 0.999 && !to_0999) to_0999 = since;
        }
      }
      if (rest.reference_frame && id == *rest.reference_frame && since) to_last = since;
      passes.push_back(std::move(pass));
    }
    std::optional<double> seed_mssim;
    if (rest.frame_before) {
      if (const auto f = frames.find(*rest.frame_before); f != frames.end()) seed_mssim = f->second.mssim;
    }
    const auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
    out.push_back({{"first_stride", rest.first_stride},
                   {"stride", rest.stride},
                   {"passes", total},
                   {"frames", rest.frames.size()},
                   {"budget_ms", rest.budget_ms},
                   {"passes_measured", measured},
                   {"passes_within_budget", within},  // slowest node <= 1.15 x the budget
                   {"mssim_before", opt(seed_mssim)},
                   {"ms_to_mssim_0_99", opt(to_099)},
                   {"ms_to_mssim_0_999", opt(to_0999)},
                   {"ms_to_reference", opt(to_last)},  // the last pass done: every pixel the reference's
                   {"pass_list", std::move(passes)}});
  }
  return out;
}

std::string RunControl::refine_line() const {
  const nlohmann::json j = refine_json();
  if (j.is_null()) return {};
  std::string line;
  for (const auto& r : j) {
    const auto ms = [&r](const char* key) {
      return r[key].is_null() ? std::string("n/a") : std::to_string(static_cast<long>(r[key].get<double>())) + " ms";
    };
    char buf[256];
    std::snprintf(buf, sizeof buf, "refinement at rest: stride %u -> %u (%u passes), %zu frames, %zu of %zu within the budget; ",
                  r["first_stride"].get<unsigned>(), r["stride"].get<unsigned>(), r["passes"].get<unsigned>(), r["frames"].get<std::size_t>(),
                  r["passes_within_budget"].get<std::size_t>(), r["passes_measured"].get<std::size_t>());
    line += buf + std::string("MS-SSIM >= 0.99 after ") + ms("ms_to_mssim_0_99") + ", >= 0.999 after " +
            ms("ms_to_mssim_0_999") + ", the reference after " + ms("ms_to_reference") + "\n";
  }
  if (!line.empty()) line.pop_back();
  return line;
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
