#pragma once
// Per-node aggregation of the plot's history: each node's frames summed up
// as a band (first quartile, median, third quartile on every axis), the
// wall's band over all frames, and the nodes whose frames sit far off the
// wall's median (docs/gui.md, "Outliers"):
//
//   m_i  = median of node i's `metric` (time_ms) over its frames in the history
//   M    = median of the m_i over the nodes that have a value
//   MAD  = median |m_i - M|;  spread = max(1.4826 MAD, min_rel * M)
//   node i is far (slow) when m_i > M + k * spread (k = 3), and, with
//   both_sides, far (fast) when m_i < M - k * spread.
//
// Medians, not means, so a few slow nodes cannot drag the reference towards
// themselves; 1.4826 MAD estimates the standard deviation of normal data;
// the floor min_rel * M keeps a wall of near-identical nodes (MAD ~ 0) from
// flagging a node 1 % off. Fewer than three nodes with a value flag nothing.
#include <cstddef>
#include <span>
#include <vector>

#include "head/pcp/axes.hpp"
#include "head/pcp/history.hpp"

namespace voltune::pcp {

struct Quartiles {
  double q1 = kMissing, median = kMissing, q3 = kMissing;  // NaN: no finite value
  std::size_t count = 0;                                   // finite values
};
// Of the finite values (NaN and +-inf are skipped), each quantile linearly
// interpolated between order statistics (R's type 7, numpy's default).
Quartiles quartiles(std::vector<double> values);
double median_of(std::vector<double> values);  // NaN when no finite value

// A band: the quartiles on each axis (indexed by index_of(AxisId)).
struct Band {
  std::size_t node = kNoNode;  // kNoNode: the whole wall
  std::size_t rows = 0;
  std::array<Quartiles, kAxisCount> axes{};
};
// Node `node`'s band on the axes listed (others stay empty).
Band node_band(const PcpHistory& history, std::size_t node, std::span<const AxisId> axes);
// The band over every node's frames.
Band wall_band(const PcpHistory& history, std::span<const AxisId> axes);

struct OutlierRule {
  AxisId metric = AxisId::TimeMs;
  double k = 3.0;
  double min_rel = 0.10;
  bool both_sides = false;
  bool operator==(const OutlierRule&) const = default;
};

struct NodeOutlier {
  std::size_t node = 0;
  double median = 0.0;  // m_i
  double ratio = 0.0;   // m_i / M
  double score = 0.0;   // (m_i - M) / spread
  bool slow = true;     // above (false: below, with both_sides)
};

struct OutlierReport {
  double wall_median = kMissing, mad = kMissing, spread = kMissing;
  double high = kMissing, low = kMissing;  // the limits M +- k spread
  std::size_t nodes = 0;                   // nodes with a value
  std::vector<double> node_medians;        // m_i by node index (NaN: none)
  std::vector<NodeOutlier> outliers;       // farthest first
  bool is_outlier(std::size_t node) const;
};
OutlierReport find_outliers(const PcpHistory& history, const OutlierRule& rule = {});

}  // namespace voltune::pcp
