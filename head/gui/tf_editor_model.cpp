#include "head/gui/tf_editor_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace voltune::gui {

std::vector<float> Histogram::log_heights() const {
  std::vector<float> out(counts.size(), 0.0f);
  const std::uint64_t top = counts.empty() ? 0 : *std::max_element(counts.begin(), counts.end());
  if (top == 0) return out;
  const double denom = std::log1p(static_cast<double>(top));
  for (std::size_t i = 0; i < counts.size(); ++i) {
    out[i] = static_cast<float>(std::log1p(static_cast<double>(counts[i])) / denom);
  }
  return out;
}

Histogram histogram_of(const Volume& volume, std::size_t bins) {
  Histogram h;
  if (bins == 0) return h;
  h.counts.assign(bins, 0);
  const std::size_t n = volume.voxel_count();
  const double scale = volume.normalise_scale(), bias = volume.normalise_bias();
  const double fbins = static_cast<double>(bins);
  const auto bin_of = [&](double stored_unit) {
    const double v = std::clamp(stored_unit * scale + bias, 0.0, 1.0);
    return std::min(static_cast<std::size_t>(v * fbins), bins - 1);
  };
  if (volume.type == VoxelType::UInt8) {
    // 256 stored values: classify each once (a 2^30-voxel jet in a second).
    std::array<std::uint64_t, 256> by_value{};
    const auto* p = reinterpret_cast<const std::uint8_t*>(volume.voxels.data());
    for (std::size_t i = 0; i < n; ++i) ++by_value[p[i]];
    for (std::size_t v = 0; v < 256; ++v) h.counts[bin_of(static_cast<double>(v) / 255.0)] += by_value[v];
  } else {
    for (std::size_t i = 0; i < n; ++i) ++h.counts[bin_of(volume.stored_unit(i))];
  }
  h.total = n;
  return h;
}

bool same_points(const std::vector<TfPoint>& a, const std::vector<TfPoint>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](const TfPoint& x, const TfPoint& y) {
           return x.value == y.value && x.rgba == y.rgba;
         });
}

std::string edited_tf_name(const std::string& base, const TransferFunction& tf) {
  std::string stem = base;
  const auto is_hex = [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); };
  if (stem.size() >= 9 && stem[stem.size() - 9] == '*' &&
      std::all_of(stem.end() - 8, stem.end(), is_hex)) {
    stem.resize(stem.size() - 9);
  }
  if (stem.size() > 200) stem.resize(200);
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(tf_fingerprint(tf)));
  return stem + "*" + std::string(hex, 8);
}

TfEditorModel::TfEditorModel(TransferFunction tf) : base_(tf), tf_(std::move(tf)) {}

void TfEditorModel::select(std::optional<std::size_t> index) {
  if (index && *index >= tf_.points.size()) index.reset();
  selected_ = index;
}

TfEditorModel::Snapshot TfEditorModel::snapshot() const { return {base_, tf_.points, selected_}; }

void TfEditorModel::restore(const Snapshot& s) {
  base_ = s.base;
  tf_.points = s.points;
  selected_ = s.selected;
  changed();
}

void TfEditorModel::before_edit(bool merge_colour, std::size_t colour_index) {
  const bool merge = merge_colour && colour_run_ == colour_index;
  colour_run_ = merge_colour ? std::optional<std::size_t>(colour_index) : std::nullopt;
  if (gesture_ || merge) return;  // the gesture's (or the colour run's) first state is on the stack
  undo_.push_back(snapshot());
  if (undo_.size() > kMaxUndo) undo_.erase(undo_.begin());
  redo_.clear();
}

void TfEditorModel::changed() {
  tf_.name = same_points(tf_.points, base_.points) ? base_.name : edited_tf_name(base_.name, tf_);
  ++revision_;
}

std::optional<std::size_t> TfEditorModel::add_point(double value, double alpha) {
  if (!std::isfinite(value) || !std::isfinite(alpha)) return std::nullopt;
  value = std::clamp(value, 0.0, 1.0);
  const glm::dvec4 c = tf_.evaluate(value);
  return add_point(TfPoint{value, {c.r, c.g, c.b, std::clamp(alpha, 0.0, 1.0)}});
}

std::optional<std::size_t> TfEditorModel::add_point(const TfPoint& point) {
  for (int c = 0; c < 4; ++c) {
    if (!std::isfinite(point.rgba[c])) return std::nullopt;
  }
  if (!std::isfinite(point.value)) return std::nullopt;
  TfPoint p = point;
  p.value = std::clamp(p.value, 0.0, 1.0);
  for (int c = 0; c < 4; ++c) p.rgba[c] = std::clamp(p.rgba[c], 0.0, 1.0);
  const auto at = std::lower_bound(tf_.points.begin(), tf_.points.end(), p.value,
                                   [](const TfPoint& q, double v) { return q.value < v; });
  if (at != tf_.points.end() && at->value - p.value < kMinGap) return std::nullopt;
  if (at != tf_.points.begin() && p.value - (at - 1)->value < kMinGap) return std::nullopt;
  before_edit();
  const auto index = static_cast<std::size_t>(at - tf_.points.begin());
  tf_.points.insert(at, p);
  selected_ = index;
  changed();
  return index;
}

bool TfEditorModel::move_point(std::size_t index, double value, double alpha) {
  if (index >= tf_.points.size() || !std::isfinite(value) || !std::isfinite(alpha)) return false;
  const double lo = index > 0 ? tf_.points[index - 1].value + kMinGap : 0.0;
  const double hi = index + 1 < tf_.points.size() ? tf_.points[index + 1].value - kMinGap : 1.0;
  TfPoint p = tf_.points[index];
  // Neighbours closer than 2 kMinGap (a loaded TF): the value stays.
  if (lo <= hi) p.value = std::clamp(value, lo, hi);
  p.rgba.a = std::clamp(alpha, 0.0, 1.0);
  if (p.value == tf_.points[index].value && p.rgba == tf_.points[index].rgba) return false;
  before_edit();
  tf_.points[index] = p;
  selected_ = index;
  changed();
  return true;
}

bool TfEditorModel::remove_point(std::size_t index) {
  if (index >= tf_.points.size() || tf_.points.size() <= 1) return false;
  before_edit();
  tf_.points.erase(tf_.points.begin() + static_cast<std::ptrdiff_t>(index));
  if (selected_) {
    if (*selected_ == index) selected_.reset();
    else if (*selected_ > index) --*selected_;
  }
  changed();
  return true;
}

bool TfEditorModel::set_colour(std::size_t index, const glm::dvec3& rgb) {
  if (index >= tf_.points.size()) return false;
  glm::dvec4 c = tf_.points[index].rgba;
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(rgb[i])) return false;
    c[i] = std::clamp(rgb[i], 0.0, 1.0);
  }
  if (c == tf_.points[index].rgba) return false;
  before_edit(true, index);
  tf_.points[index].rgba = c;
  selected_ = index;
  changed();
  return true;
}

Result<bool> TfEditorModel::set_points(const std::vector<TfPoint>& points) {
  TransferFunction candidate{tf_.name, points};
  if (auto s = validate(candidate, "transfer-function points"); !s) return s.error();
  if (same_points(points, tf_.points)) return false;
  before_edit();
  tf_.points = points;
  if (selected_ && *selected_ >= tf_.points.size()) selected_.reset();
  changed();
  return true;
}

bool TfEditorModel::load(TransferFunction tf) {
  if (tf.name == base_.name && same_points(tf.points, base_.points) && same_points(tf.points, tf_.points)) {
    return false;
  }
  before_edit();
  base_ = tf;
  tf_ = std::move(tf);
  selected_.reset();
  changed();
  return true;
}

void TfEditorModel::begin_gesture() {
  if (gesture_) return;
  gesture_ = snapshot();
  colour_run_.reset();
}

void TfEditorModel::end_gesture() {
  if (!gesture_) return;
  Snapshot before = std::move(*gesture_);
  gesture_.reset();
  if (same_points(before.points, tf_.points) && before.base.name == base_.name) return;  // nothing changed
  undo_.push_back(std::move(before));
  if (undo_.size() > kMaxUndo) undo_.erase(undo_.begin());
  redo_.clear();
}

bool TfEditorModel::undo() {
  end_gesture();
  colour_run_.reset();
  if (undo_.empty()) return false;
  redo_.push_back(snapshot());
  Snapshot s = std::move(undo_.back());
  undo_.pop_back();
  restore(s);
  return true;
}

bool TfEditorModel::redo() {
  end_gesture();
  colour_run_.reset();
  if (redo_.empty()) return false;
  undo_.push_back(snapshot());
  Snapshot s = std::move(redo_.back());
  redo_.pop_back();
  restore(s);
  return true;
}

std::optional<std::size_t> TfEditorModel::hit(double x, double y, double rx, double ry) const {
  if (!(rx > 0.0) || !(ry > 0.0)) return std::nullopt;
  std::optional<std::size_t> best;
  double best_d = 1.0;
  for (std::size_t i = 0; i < tf_.points.size(); ++i) {
    const double dx = (tf_.points[i].value - x) / rx, dy = (tf_.points[i].rgba.a - y) / ry;
    const double d = dx * dx + dy * dy;
    if (d <= best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

}  // namespace voltune::gui
