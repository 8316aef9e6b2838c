#include "head/pcp/model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace voltune::pcp {

namespace {

std::optional<double> present(double v) {
  if (std::isnan(v)) return std::nullopt;
  return v;
}

Error axis_error(AxisId id, const std::string& what) {
  return make_error("axis " + std::string(axis_def(id).key) + ": " + what);
}

// Drag-to-reorder on a vector: element `from` ends at `to`.
template <class T>
void move_element(std::vector<T>& v, std::size_t from, std::size_t to) {
  const auto b = v.begin();
  const auto f = static_cast<std::ptrdiff_t>(from), t = static_cast<std::ptrdiff_t>(to);
  if (from < to) std::rotate(b + f, b + f + 1, b + t + 1);
  else if (from > to) std::rotate(b + t, b + f, b + f + 1);
}

}  // namespace

struct PcpModel::Frame {
  float x_left = 0.0f, x_right = 0.0f;
  float y_extent_bottom = 0.0f;  // y of t = -kBottomExtent
  float axis_len = 0.0f;         // pixels from t = 0 to t = 1

  float x_of(std::size_t i, std::size_t count) const {
    if (count <= 1) return 0.5f * (x_left + x_right);
    return x_left + (x_right - x_left) * static_cast<float>(i) / static_cast<float>(count - 1);
  }
  float y_of(double t) const {
    return y_extent_bottom - static_cast<float>(t + AxisBands::kBottomExtent) * axis_len;
  }
};

PcpModel::PcpModel() { reset_axes(); }

// --- data

std::size_t PcpModel::node_for(const std::string& id) {
  for (std::size_t i = 0; i < node_ids_.size(); ++i)
    if (node_ids_[i] == id) return i;
  node_ids_.push_back(id);
  return node_ids_.size() - 1;
}

void PcpModel::set_holding(bool holding) {
  holding_ = holding;
  if (!holding) release_held();
}

void PcpModel::release_held() {
  if (held_.empty()) return;
  bool changed = false;
  for (const auto& e : held_) changed |= history_.add(e) != AddOutcome::DroppedOld;
  held_.clear();
  if (changed) invalidate();
}

AddOutcome PcpModel::add(const MetricRecord& record) {
  const std::size_t node = node_for(record.node);
  if (holding_) {
    held_.push_back(make_entry(record, node));
    return AddOutcome::Inserted;  // as far as the caller can know yet
  }
  const AddOutcome outcome = history_.add(make_entry(record, node));
  if (outcome != AddOutcome::DroppedOld) invalidate();
  return outcome;
}

void PcpModel::set_history_frames(std::size_t n) {
  history_.set_frames(n);
  invalidate();
}

void PcpModel::clear() {
  history_.clear();
  invalidate();
}

void PcpModel::set_nodes(const std::vector<std::string>& ids) {
  std::vector<std::string> order;
  for (const auto& id : ids)
    if (std::find(order.begin(), order.end(), id) == order.end()) order.push_back(id);
  for (const auto& id : node_ids_)
    if (std::find(order.begin(), order.end(), id) == order.end()) order.push_back(id);
  std::vector<std::size_t> new_index(node_ids_.size());
  for (std::size_t i = 0; i < node_ids_.size(); ++i)
    new_index[i] = static_cast<std::size_t>(std::find(order.begin(), order.end(), node_ids_[i]) - order.begin());
  history_.renumber_nodes(new_index);
  node_ids_ = std::move(order);
  invalidate();
}

std::optional<std::size_t> PcpModel::node_index(std::string_view id) const {
  for (std::size_t i = 0; i < node_ids_.size(); ++i)
    if (node_ids_[i] == id) return i;
  return std::nullopt;
}

void PcpModel::set_show_refinement(bool show) {
  if (show == show_refinement_) return;
  show_refinement_ = show;
  invalidate();
}

void PcpModel::set_aggregation(Aggregation a) {
  if (a == aggregation_) return;
  aggregation_ = a;
  invalidate();
}

const std::vector<PcpLine>& PcpModel::lines() const {
  if (lines_dirty_) {
    if (aggregation_ == Aggregation::PerNode) history_.per_node_lines_into(lines_, show_refinement_);  // reuses the buffer
    else lines_ = history_.global_lines(show_refinement_);
    lines_dirty_ = false;
  }
  return lines_;
}

void PcpModel::invalidate() const {
  ++revision_;
  lines_dirty_ = true;
  ranges_dirty_ = true;
}

// --- axes

std::vector<AxisId> PcpModel::visible_axes() const {
  std::vector<AxisId> v;
  for (AxisId id : order_)
    if (visible(id)) v.push_back(id);
  return v;
}

void PcpModel::set_visible(AxisId id, bool on) {
  settings_[index_of(id)].visible = on;
  touch();
}

bool PcpModel::move_axis(std::size_t from, std::size_t to) {
  if (from >= order_.size() || to >= order_.size()) return false;
  move_element(order_, from, to);
  touch();
  return true;
}

bool PcpModel::move_visible_axis(std::size_t from, std::size_t to) {
  std::vector<std::size_t> slots;
  for (std::size_t i = 0; i < order_.size(); ++i)
    if (visible(order_[i])) slots.push_back(i);
  if (from >= slots.size() || to >= slots.size()) return false;
  std::vector<AxisId> shown;
  for (std::size_t s : slots) shown.push_back(order_[s]);
  move_element(shown, from, to);
  for (std::size_t k = 0; k < slots.size(); ++k) order_[slots[k]] = shown[k];
  touch();
  return true;
}

void PcpModel::set_auto_range(AxisId id, double pad) {
  auto& s = settings_[index_of(id)];
  s.auto_range = true;
  s.pad = std::isfinite(pad) ? std::max(0.0, pad) : 0.05;
  ranges_dirty_ = true;
  touch();
}

Status PcpModel::set_fixed_range(AxisId id, double min, double max) {
  auto& s = settings_[index_of(id)];
  if (!std::isfinite(min) || !std::isfinite(max) || !(min < max)) {
    std::ostringstream m;
    m << "fixed range [" << min << ", " << max << "] needs finite min < max";
    return axis_error(id, m.str());
  }
  if (s.scale == Scale::Log && min <= 0.0) {
    std::ostringstream m;
    m << "fixed range [" << min << ", " << max << "] on a log axis needs min > 0";
    return axis_error(id, m.str());
  }
  s.auto_range = false;
  s.fixed_min = min;
  s.fixed_max = max;
  ranges_dirty_ = true;
  touch();
  return ok_status();
}

Status PcpModel::set_scale(AxisId id, Scale scale) {
  auto& s = settings_[index_of(id)];
  if (scale == Scale::Log) {
    if (axis_def(id).kind != AxisKind::Continuous) return axis_error(id, "a toggle or categorical axis has no log scale");
    if (!s.auto_range && s.fixed_min <= 0.0) return axis_error(id, "log scale needs a fixed range with min > 0");
  }
  s.scale = scale;
  ranges_dirty_ = true;
  touch();
  return ok_status();
}

void PcpModel::set_inverted(AxisId id, bool inverted) {
  settings_[index_of(id)].inverted = inverted;
  touch();
}

void PcpModel::reset_axes() {
  order_.clear();
  for (const auto& d : axis_defs()) {
    order_.push_back(d.id);
    settings_[index_of(d.id)] = default_axis_settings(d.id);
  }
  ranges_dirty_ = true;
  touch();
}

void PcpModel::ensure_ranges() const {
  if (!ranges_dirty_) return;
  // effective_range depends only on the least and greatest value it takes
  // (finite; positive on a log axis), so one pass over the lines finds those
  // for every axis and each axis' range is computed from its two: reading
  // 1e5 lines once instead of once per axis (~20x less memory traffic).
  const auto& ls = lines();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::array<double, kAxisCount> lo, hi, plo, phi;
  lo.fill(kInf);
  hi.fill(-kInf);
  plo.fill(kInf);
  phi.fill(-kInf);
  for (const auto& l : ls) {
    for (std::size_t a = 0; a < kAxisCount; ++a) {
      const double v = l.values[a];
      if (!std::isfinite(v)) continue;
      lo[a] = std::min(lo[a], v);
      hi[a] = std::max(hi[a], v);
      if (v > 0.0) {
        plo[a] = std::min(plo[a], v);
        phi[a] = std::max(phi[a], v);
      }
    }
  }
  for (const auto& d : axis_defs()) {
    const std::size_t a = index_of(d.id);
    const bool log = settings_[a].scale == Scale::Log;
    const double ends[2] = {log ? plo[a] : lo[a], log ? phi[a] : hi[a]};
    const bool any = ends[0] <= ends[1];
    ranges_[a] = effective_range(d, settings_[a], std::span<const double>(ends, any ? 2 : 0), node_ids_.size());
  }
  ranges_dirty_ = false;
}

AxisRange PcpModel::range(AxisId id) const {
  ensure_ranges();
  return ranges_[index_of(id)];
}

AxisPosition PcpModel::position(AxisId id, std::optional<double> value) const {
  return axis_position(settings(id), range(id), value);
}

std::optional<float> PcpModel::normalised(AxisId id, std::optional<double> value) const {
  const AxisPosition p = position(id, value);
  if (p.kind != AxisPosition::Inside) return std::nullopt;
  return static_cast<float>(p.t);
}

std::vector<Tick> PcpModel::ticks(AxisId id, int target_count) const {
  return axis_ticks(axis_def(id), settings(id), range(id), node_ids_, target_count);
}

// --- colour

std::vector<Rgba> PcpModel::line_colours() const {
  const auto& ls = lines();
  std::vector<Rgba> colours(ls.size());
  if (colour_mode_ == ColourMode::ByNode) {
    for (std::size_t i = 0; i < ls.size(); ++i)
      colours[i] = ls[i].refinement ? kRefinementColour : ls[i].node == kNoNode ? kWallColour : node_colour(ls[i].node);
    return colours;
  }
  std::vector<std::uint64_t> frames;
  frames.reserve(ls.size());
  for (const auto& l : ls)  // passes are newer than the user's last frame but must not take its "newest" colour
    if (!l.refinement) frames.push_back(l.frame_id);
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  const double denom = frames.size() > 1 ? static_cast<double>(frames.size() - 1) : 0.0;
  for (std::size_t i = 0; i < ls.size(); ++i) {
    const auto rank = static_cast<double>(std::lower_bound(frames.begin(), frames.end(), ls[i].frame_id) - frames.begin());
    colours[i] = ls[i].refinement ? kRefinementColour : chronological_colour(denom > 0.0 ? rank / denom : 1.0);
  }
  return colours;
}

// --- brushes

void PcpModel::add_brush(AxisId id, const Brush& brush) {
  brushes_[index_of(id)].push_back(brush);
  ++brush_revision_;
}

void PcpModel::add_brush_normalised(AxisId id, double t0, double t1) {
  add_brush(id, brush_from_normalised(settings(id), range(id), t0, t1));
}

bool PcpModel::remove_brush(AxisId id, std::size_t index) {
  auto& list = brushes_[index_of(id)];
  if (index >= list.size()) return false;
  list.erase(list.begin() + static_cast<std::ptrdiff_t>(index));
  ++brush_revision_;
  return true;
}

void PcpModel::clear_brushes(AxisId id) {
  brushes_[index_of(id)].clear();
  ++brush_revision_;
}

void PcpModel::clear_brushes() {
  for (auto& list : brushes_) list.clear();
  ++brush_revision_;
}

bool PcpModel::has_active_brushes() const {
  for (AxisId id : order_)
    if (visible(id) && !brushes(id).empty()) return true;
  return false;
}

bool PcpModel::is_selected(const PcpLine& line) const {
  for (AxisId id : order_) {
    const auto& list = brushes(id);
    if (list.empty() || !visible(id)) continue;
    if (!any_brush_contains(list, line.values[index_of(id)])) return false;
  }
  return true;
}

std::size_t PcpModel::selected_count() const {
  std::size_t n = 0;
  for (const auto& l : lines()) n += is_selected(l) ? 1 : 0;
  return n;
}

std::vector<SelectedFrame> PcpModel::selected_frames(std::size_t limit) const {
  const auto& ls = lines();
  std::vector<std::size_t> picked;
  for (std::size_t i = 0; i < ls.size(); ++i)
    if (is_selected(ls[i])) picked.push_back(i);
  const auto newer = [&](std::size_t a, std::size_t b) {
    return ls[a].frame_id != ls[b].frame_id ? ls[a].frame_id > ls[b].frame_id : ls[a].node < ls[b].node;
  };
  if (picked.size() > limit) {
    std::partial_sort(picked.begin(), picked.begin() + static_cast<std::ptrdiff_t>(limit), picked.end(), newer);
    picked.resize(limit);
  }
  std::vector<SelectedFrame> out;
  out.reserve(picked.size());
  for (std::size_t i : picked) {
    const PcpLine& l = ls[i];
    SelectedFrame f;
    f.node = l.node;
    if (l.node != kNoNode && l.node < node_ids_.size()) f.node_id = node_ids_[l.node];
    f.frame_id = l.frame_id;
    f.params = l.params;
    f.mixed = l.mixed;
    f.node_count = l.node_count;
    f.values = l.values;
    auto v = [&](AxisId id) { return present(l.values[index_of(id)]); };
    f.time_ms = v(AxisId::TimeMs);
    f.frame_ms = v(AxisId::FrameMs);
    f.samples = v(AxisId::Samples);
    f.ert_percent = v(AxisId::ErtPercent);
    f.psnr = v(AxisId::Psnr);
    f.mssim = v(AxisId::Mssim);
    out.push_back(std::move(f));
  }
  std::stable_sort(out.begin(), out.end(), [](const SelectedFrame& a, const SelectedFrame& b) {
    return a.frame_id != b.frame_id ? a.frame_id > b.frame_id : a.node < b.node;
  });
  return out;
}

// --- geometry

PcpModel::Frame PcpModel::frame(float width, float height, const Margins& m) const {
  Frame f;
  f.x_left = m.left;
  f.x_right = std::max(m.left, width - m.right);
  const float y_top = m.top;
  const float y_bottom = std::max(m.top, height - m.bottom);
  f.y_extent_bottom = y_bottom;
  const double extent = 1.0 + AxisBands::kTopExtent + AxisBands::kBottomExtent;
  f.axis_len = (y_bottom - y_top) / static_cast<float>(extent);
  return f;
}

std::vector<PolylineGeometry> PcpModel::layout(float width, float height, const Margins& margins) const {
  std::vector<PolylineGeometry> out;
  layout_into(out, width, height, margins);
  return out;
}

void PcpModel::layout_into(std::vector<PolylineGeometry>& out, float width, float height,
                           const Margins& margins) const {
  const auto& ls = lines();
  ensure_ranges();
  const Frame fr = frame(width, height, margins);
  const std::vector<AxisId> axes = visible_axes();
  std::vector<float> xs(axes.size());
  for (std::size_t k = 0; k < axes.size(); ++k) xs[k] = fr.x_of(k, axes.size());
  const std::vector<Rgba> colours = line_colours();

  out.resize(ls.size());
  for (std::size_t i = 0; i < ls.size(); ++i) {
    const PcpLine& l = ls[i];
    PolylineGeometry& g = out[i];
    g.line = i;
    g.node = l.node;
    g.frame_id = l.frame_id;
    g.colour = colours[i];
    g.selected = is_selected(l);
    g.points.resize(axes.size());
    g.kinds.resize(axes.size());
    for (std::size_t k = 0; k < axes.size(); ++k) {
      const std::size_t a = index_of(axes[k]);
      const AxisPosition p = axis_position(settings_[a], ranges_[a], l.values[a]);
      g.points[k] = {xs[k], fr.y_of(p.t)};
      g.kinds[k] = p.kind;
    }
  }
}

std::vector<AxisGeometry> PcpModel::axes_layout(float width, float height, const Margins& margins,
                                                int target_ticks) const {
  ensure_ranges();
  const Frame fr = frame(width, height, margins);
  const std::vector<AxisId> axes = visible_axes();
  std::vector<AxisGeometry> out(axes.size());
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const AxisId id = axes[k];
    const AxisDef& d = axis_def(id);
    const AxisSettings& s = settings(id);
    AxisGeometry& g = out[k];
    g.id = id;
    g.label = d.label;
    g.unit = d.unit;
    g.x = fr.x_of(k, axes.size());
    g.y_bottom = fr.y_of(0.0);
    g.y_top = fr.y_of(1.0);
    g.y_above = fr.y_of(AxisBands::above_t(s.inverted));
    g.y_below = fr.y_of(AxisBands::below_t(s.inverted));
    g.y_pos_infinite = fr.y_of(AxisBands::pos_infinite_t(s.inverted));
    g.y_neg_infinite = fr.y_of(AxisBands::neg_infinite_t(s.inverted));
    g.y_missing = fr.y_of(AxisBands::missing_t());
    g.band_height = static_cast<float>(AxisBands::kGap) * fr.axis_len;
    g.range = ranges_[index_of(id)];
    g.settings = s;
    for (auto& t : axis_ticks(d, s, g.range, node_ids_, target_ticks))
      g.ticks.push_back({fr.y_of(t.t), t.value, std::move(t.label)});
    for (const Brush& b : brushes(id)) {
      if (auto span = brush_span(s, g.range, b)) {
        const float y0 = fr.y_of(span->t_hi), y1 = fr.y_of(span->t_lo);
        g.brush_y.emplace_back(std::min(y0, y1), std::max(y0, y1));
      }
    }
  }
  return out;
}

}  // namespace voltune::pcp
