#include "common/budget_controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/baseline_controllers.hpp"
#include "common/voltune_controller.hpp"

namespace voltune {

void WallFrameTracker::add(const MetricRecord& r) {
  auto [it, fresh] = frames_.try_emplace(r.frame_id);
  Partial& p = it->second;
  if (fresh || p.frame.records == 0) {
    p.frame.frame_id = r.frame_id;
    p.frame.params = r.params;
  }
  const double t = r.time_ms ? *r.time_ms : r.frame_ms;
  p.frame.slowest_ms = std::max(p.frame.slowest_ms, std::isfinite(t) ? t : 0.0);
  ++p.frame.records;
  if (r.mssim && std::isfinite(*r.mssim)) {
    const double area = static_cast<double>(r.view.tile.width) * r.view.tile.height;
    p.mssim_sum += *r.mssim * area;
    p.mssim_area += area;
    p.frame.mssim = p.mssim_sum / p.mssim_area;
  }
  while (frames_.size() > keep_) frames_.erase(frames_.begin());
}

void WallFrameTracker::expect(std::uint64_t frame_id, std::size_t asked) {
  Partial& p = frames_[frame_id];
  p.frame.frame_id = frame_id;
  p.expected = std::max<std::size_t>(1, asked);
  while (frames_.size() > keep_) frames_.erase(frames_.begin());
}

std::vector<WallFrame> WallFrameTracker::complete_frames() const {
  std::vector<WallFrame> out;
  for (const auto& [id, p] : frames_) {
    if (complete(p)) out.push_back(p.frame);
  }
  return out;
}

std::optional<WallFrame> WallFrameTracker::newest_complete() const {
  for (auto it = frames_.rbegin(); it != frames_.rend(); ++it) {
    if (complete(it->second)) return it->second.frame;
  }
  return std::nullopt;
}

std::optional<WallFrame> BudgetController::take_new_frame() {
  auto f = frames_.newest_complete();
  if (!f || f->frame_id <= last_taken_) return std::nullopt;
  last_taken_ = f->frame_id;
  return f;
}

std::string control_label(const RenderParams& p, std::span<const std::string> toggles) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "sd=%.6g f=%.6g", p.sample_dist, p.image_factor);
  std::string out = buf;
  for (const auto& name : toggles) {
    if (const ParamRow* row = find_param(name)) out += (toggle_state(*row, p) ? " " : " -") + name;
  }
  return out;
}

namespace {

Status check_grid(const std::vector<double>& values, std::string_view key, const std::string& what) {
  const ParamRow* row = find_param(key);
  if (values.empty()) return make_error(what + ": needs at least one value");
  for (double v : values) {
    if (!std::isfinite(v) || v < row->lo || v > row->hi) {
      return make_error(what + ": " + std::to_string(v) + " is out of range [" + std::to_string(row->lo) + ", " +
                        std::to_string(row->hi) + "]");
    }
  }
  return ok_status();
}

}  // namespace

Status validate(const ControllerOptions& o) {
  if (o.nodes == 0) return make_error("controller: needs at least one node");
  if (auto s = check_grid(o.sample_dists, "sampleDist", "controller sample_dists"); !s) return s;
  if (auto s = check_grid(o.image_factors, "imageFactor", "controller image_factors"); !s) return s;
  for (const auto& name : o.toggles) {
    const ParamRow* row = find_param(name);
    if (row == nullptr || row->sweep != SweepUse::Toggle || row->toggle_name() != name) {
      std::string known;
      for (const auto& r : render_param_table()) {
        if (r.sweep == SweepUse::Toggle) known += (known.empty() ? "" : ", ") + std::string(r.toggle_name());
      }
      return make_error("controller_toggles: '" + name + "' is not a toggle (known: " + known + ")");
    }
  }
  if (o.toggles.size() > 6) return make_error("controller_toggles: at most 6 (each doubles the candidates)");
  if (!(o.keep_low > 0 && o.keep_low <= o.switch_up && o.switch_up <= o.target && o.target <= 1.0 &&
        o.keep_high >= 1.0 && o.emergency >= o.keep_high && o.switch_gain >= 0.0 && o.switch_gain < 1.0)) {
    return make_error("controller: needs 0 < keep_low <= switch_up <= target <= 1 <= keep_high <= emergency "
                      "and switch_gain in [0, 1)");
  }
  if (!(o.max_image_factor >= 1.0 && o.max_image_factor <= 64.0)) {
    return make_error("controller max_image_factor: must be in [1, 64]");
  }
  if (!(o.dfr_damping > 0.0 && o.dfr_damping <= 1.0)) return make_error("controller dfr_damping: must be in (0, 1]");
  return ok_status();
}

std::unique_ptr<BudgetController> make_controller(ControllerKind kind, const ControllerOptions& options) {
  switch (kind) {
    case ControllerKind::Voltune: return std::make_unique<VoltuneController>(options);
    case ControllerKind::Vtk: return std::make_unique<VtkController>(options);
    case ControllerKind::Dfr: return std::make_unique<DfrController>(options);
  }
  return nullptr;
}

ControlSummary summarize_control(std::span<const ControlledFrame> frames, std::span<const std::string> toggles) {
  ControlSummary s;
  s.frames = frames.size();
  if (frames.empty()) return s;
  double within = 0, over = 0, under = 0, mssim = 0;
  std::string previous;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    const double rel = (f.frame.slowest_ms - f.budget_ms) / f.budget_ms;
    if (std::abs(rel) <= 0.15) ++within;
    else if (rel > 0) ++over;
    else ++under;
    if (f.frame.mssim) {
      mssim += *f.frame.mssim;
      ++s.mssim_frames;
    }
    const std::string label = control_label(f.frame.params, toggles);
    if (i > 0 && label != previous) ++s.switches;
    previous = label;
  }
  const double n = static_cast<double>(frames.size());
  s.within_15 = within / n;
  s.over_15 = over / n;
  s.under_15 = under / n;
  if (s.mssim_frames > 0) s.mean_mssim = mssim / static_cast<double>(s.mssim_frames);
  return s;
}

}  // namespace voltune
