#include "head/pcp/density.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace voltune::pcp {

namespace {
using Clock = std::chrono::steady_clock;
constexpr double kLow = -AxisBands::kBottomExtent;
constexpr double kSpan = 1.0 + AxisBands::kTopExtent + AxisBands::kBottomExtent;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
}  // namespace

std::size_t density_bin(double t, std::size_t bins) {
  const double u = (t - kLow) / kSpan * static_cast<double>(bins);
  if (!(u > 0.0)) return 0;  // NaN too
  return std::min(bins - 1, static_cast<std::size_t>(u));
}

double density_bin_t_lo(std::size_t bin, std::size_t bins) {
  return kLow + kSpan * static_cast<double>(bin) / static_cast<double>(bins);
}

double density_bin_t_hi(std::size_t bin, std::size_t bins) { return density_bin_t_lo(bin + 1, bins); }

DensityModel::DensityModel(std::size_t bins) : bins_(std::clamp<std::size_t>(bins, 2, 1024)) {}

bool DensityModel::update(const PcpModel& model) {
  const bool rebin = !have_ || model.revision() != seen_revision_;
  const bool reselect = rebin || model.brush_revision() != seen_brush_revision_;
  if (!reselect) return false;
  if (rebin) bin_rows(model);
  count_selected(model);
  have_ = true;
  seen_revision_ = model.revision();
  seen_brush_revision_ = model.brush_revision();
  ++counts_revision_;
  return true;
}

void DensityModel::bin_rows(const PcpModel& model) {
  const auto t0 = Clock::now();
  const auto& lines = model.lines();
  axes_ = model.visible_axes();
  rows_ = lines.size();
  const std::size_t na = axes_.size();
  binned_.resize(rows_ * na);
  std::vector<std::size_t> index(na);
  std::vector<AxisSettings> settings(na);
  std::vector<AxisRange> ranges(na);
  for (std::size_t k = 0; k < na; ++k) {
    index[k] = index_of(axes_[k]);
    settings[k] = model.settings(axes_[k]);
    ranges[k] = model.range(axes_[k]);
  }
  // Row by row: every line is read once (they are ~400 bytes apart).
  for (std::size_t i = 0; i < rows_; ++i) {
    for (std::size_t k = 0; k < na; ++k) {
      const AxisPosition p = axis_position(settings[k], ranges[k], lines[i].values[index[k]]);
      binned_[i * na + k] = static_cast<std::uint16_t>(density_bin(p.t, bins_));
    }
  }
  pairs_.assign(na > 1 ? na - 1 : 0, PairCounts{});
  for (std::size_t k = 0; k + 1 < na; ++k) {
    PairCounts& pc = pairs_[k];
    pc.all.assign(bins_ * bins_, 0);
    for (std::size_t i = 0; i < rows_; ++i) ++pc.all[binned_[i * na + k] * bins_ + binned_[i * na + k + 1]];
    pc.max_all = pc.all.empty() ? 0 : *std::max_element(pc.all.begin(), pc.all.end());
  }
  last_bin_ms_ = ms_since(t0);
}

void DensityModel::count_selected(const PcpModel& model) {
  const auto t0 = Clock::now();
  const auto& lines = model.lines();
  const std::size_t na = axes_.size();
  selected_.resize(rows_);
  selected_rows_ = 0;
  const bool brushing = model.has_active_brushes();
  for (std::size_t i = 0; i < rows_; ++i) {
    selected_[i] = !brushing || model.is_selected(lines[i]) ? 1 : 0;
    selected_rows_ += selected_[i];
  }
  for (std::size_t k = 0; k + 1 < na; ++k) {
    PairCounts& pc = pairs_[k];
    if (!brushing) {
      pc.selected = pc.all;
      pc.max_selected = pc.max_all;
      continue;
    }
    pc.selected.assign(bins_ * bins_, 0);
    for (std::size_t i = 0; i < rows_; ++i) {
      if (selected_[i] != 0) ++pc.selected[binned_[i * na + k] * bins_ + binned_[i * na + k + 1]];
    }
    pc.max_selected = *std::max_element(pc.selected.begin(), pc.selected.end());
  }
  last_select_ms_ = ms_since(t0);
}

}  // namespace voltune::pcp
