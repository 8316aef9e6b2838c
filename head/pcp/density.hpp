#pragma once
// The plot's density mode: instead of one poly-line per row, each pair of
// adjacent visible axes gets a 2D histogram (bins on the left axis x bins on
// the right one) of the rows between them, which a view draws as one
// translucent band per occupied bin pair, its opacity from the count. So
// what it costs to draw depends on the bins, not the rows, and a plot of
// 1e5 rows stays readable where lines would be a solid block.
//
// Counted on the CPU: the rows are already on the CPU (the records arrive
// there and the model extracts their values), binning 1e5 rows x 12 axes is
// a few milliseconds done once per change, and the result (at most
// bins^2 x pairs counts) is what the draw list needs; a GPU pass would add
// an upload of the rows and a read-back for the same numbers.
//
// Bins span an axis' whole drawn extent, outlier bands included
// (t in [-AxisBands::kBottomExtent, 1 + AxisBands::kTopExtent]), so rows in
// the bands (> max, +inf, NaN, ...) are counted where they are drawn.
// Brushing: the selected rows (PcpModel::is_selected) are counted again on
// their own, for drawing them highlighted over the rest.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "head/pcp/model.hpp"

namespace voltune::pcp {

inline constexpr std::size_t kDefaultDensityBins = 48;

// The bin of axis position t (clamped into the extent), and a bin's t span.
std::size_t density_bin(double t, std::size_t bins);
double density_bin_t_lo(std::size_t bin, std::size_t bins);
double density_bin_t_hi(std::size_t bin, std::size_t bins);

struct PairCounts {
  std::vector<std::uint32_t> all, selected;  // [left_bin * bins + right_bin]
  std::uint32_t max_all = 0, max_selected = 0;
};

class DensityModel {
 public:
  explicit DensityModel(std::size_t bins = kDefaultDensityBins);

  // Brings the counts up to date with the model: the rows are re-binned when
  // the lines, ranges or axes changed (model.revision()), only the selected
  // counts when just the brushes did. True when any count changed.
  bool update(const PcpModel& model);

  std::size_t bins() const { return bins_; }
  // The visible axes the counts are for, in order; pair(k) lies between
  // axes()[k] and axes()[k + 1].
  const std::vector<AxisId>& axes() const { return axes_; }
  std::size_t pairs() const { return pairs_.size(); }
  const PairCounts& pair(std::size_t k) const { return pairs_[k]; }
  std::size_t rows() const { return rows_; }
  std::size_t selected_rows() const { return selected_rows_; }
  // Per line of model.lines(): 1 when the brushes select it.
  const std::vector<std::uint8_t>& selected() const { return selected_; }
  // The bin of line `row` on axes()[k].
  std::uint16_t bin_of(std::size_t row, std::size_t k) const { return binned_[row * axes_.size() + k]; }
  // Changes whenever a count does (a view's cache key).
  std::uint64_t counts_revision() const { return counts_revision_; }
  double last_bin_ms() const { return last_bin_ms_; }      // the last re-binning of the rows
  double last_select_ms() const { return last_select_ms_; }  // the last selection recount

 private:
  void bin_rows(const PcpModel& model);
  void count_selected(const PcpModel& model);

  std::size_t bins_;
  std::vector<AxisId> axes_;
  std::vector<std::uint16_t> binned_;  // rows x axes
  std::vector<std::uint8_t> selected_;
  std::vector<PairCounts> pairs_;
  std::size_t rows_ = 0, selected_rows_ = 0;
  bool have_ = false;
  std::uint64_t seen_revision_ = 0, seen_brush_revision_ = 0, counts_revision_ = 0;
  double last_bin_ms_ = 0.0, last_select_ms_ = 0.0;
};

}  // namespace voltune::pcp
