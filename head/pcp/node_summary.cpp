#include "head/pcp/node_summary.hpp"

#include <algorithm>
#include <cmath>

namespace voltune::pcp {

namespace {

void drop_non_finite(std::vector<double>& v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
}

template <class Entries>
Band band_of(const Entries& entries, std::size_t node, std::size_t rows, std::span<const AxisId> axes) {
  Band b;
  b.node = node;
  b.rows = rows;
  // One pass over the entries fills every axis' column.
  std::vector<std::vector<double>> columns(axes.size());
  for (auto& c : columns) c.reserve(rows);
  entries([&](const HistoryEntry& e) {
    for (std::size_t k = 0; k < axes.size(); ++k) columns[k].push_back(e.values[index_of(axes[k])]);
  });
  for (std::size_t k = 0; k < axes.size(); ++k) b.axes[index_of(axes[k])] = quartiles(std::move(columns[k]));
  return b;
}

}  // namespace

Quartiles quartiles(std::vector<double> values) {
  drop_non_finite(values);
  Quartiles q;
  q.count = values.size();
  if (values.empty()) return q;
  // Linear time: each quantile needs two order statistics; nth_element
  // leaves the ones it passed partitioned, so the ranges shrink.
  const auto quantile = [&](double p, std::size_t from) {
    const double h = p * static_cast<double>(values.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(h));
    const auto first = values.begin() + static_cast<std::ptrdiff_t>(from);
    std::nth_element(first, values.begin() + static_cast<std::ptrdiff_t>(lo), values.end());
    const double a = values[lo];
    double b = a;
    if (lo + 1 < values.size()) b = *std::min_element(values.begin() + static_cast<std::ptrdiff_t>(lo + 1), values.end());
    return std::pair{a + (h - static_cast<double>(lo)) * (b - a), lo};
  };
  const auto [q1, i1] = quantile(0.25, 0);
  const auto [m, i2] = quantile(0.5, i1);
  const auto [q3, i3] = quantile(0.75, i2);
  (void)i3;
  q.q1 = q1;
  q.median = m;
  q.q3 = q3;
  return q;
}

double median_of(std::vector<double> values) { return quartiles(std::move(values)).median; }

Band node_band(const PcpHistory& history, std::size_t node, std::span<const AxisId> axes) {
  const auto entries = history.node_entries(node);
  return band_of([&](auto f) { for (const auto& e : entries) f(e); }, node, entries.size(), axes);
}

Band wall_band(const PcpHistory& history, std::span<const AxisId> axes) {
  return band_of(
      [&](auto f) {
        for (std::size_t n = 0; n < history.node_slots(); ++n)
          for (const auto& e : history.node_entries(n)) f(e);
      },
      kNoNode, history.size(), axes);
}

bool OutlierReport::is_outlier(std::size_t node) const {
  return std::any_of(outliers.begin(), outliers.end(), [&](const NodeOutlier& o) { return o.node == node; });
}

OutlierReport find_outliers(const PcpHistory& history, const OutlierRule& rule) {
  OutlierReport r;
  const std::size_t a = index_of(rule.metric);
  r.node_medians.assign(history.node_slots(), kMissing);
  std::vector<double> medians, column;
  for (std::size_t n = 0; n < history.node_slots(); ++n) {
    column.clear();
    for (const auto& e : history.node_entries(n)) column.push_back(e.values[a]);
    r.node_medians[n] = median_of(column);
    if (std::isfinite(r.node_medians[n])) medians.push_back(r.node_medians[n]);
  }
  r.nodes = medians.size();
  if (medians.empty()) return r;
  r.wall_median = median_of(medians);
  std::vector<double> deviations;
  for (double m : medians) deviations.push_back(std::fabs(m - r.wall_median));
  r.mad = median_of(deviations);
  r.spread = std::max(1.4826 * r.mad, rule.min_rel * std::fabs(r.wall_median));
  r.high = r.wall_median + rule.k * r.spread;
  r.low = r.wall_median - rule.k * r.spread;
  if (r.nodes < 3 || !(r.spread > 0.0)) return r;
  for (std::size_t n = 0; n < r.node_medians.size(); ++n) {
    const double m = r.node_medians[n];
    if (!std::isfinite(m)) continue;
    const bool high = m > r.high, low = rule.both_sides && m < r.low;
    if (!high && !low) continue;
    r.outliers.push_back({n, m, r.wall_median != 0.0 ? m / r.wall_median : 0.0, (m - r.wall_median) / r.spread, high});
  }
  std::sort(r.outliers.begin(), r.outliers.end(),
            [](const NodeOutlier& x, const NodeOutlier& y) { return std::fabs(x.score) > std::fabs(y.score); });
  return r;
}

}  // namespace voltune::pcp
