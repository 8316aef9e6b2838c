#pragma once
// What the plot shows beside its rows at scale, kept up to date with the
// model: the outlier report (node_summary.hpp), the wall's band and one band
// per outlier node, on the visible axes. Recomputed only when the model or
// the rule changed, so a view and the side panel may ask every frame.
#include <cstdint>
#include <vector>

#include "head/pcp/model.hpp"
#include "head/pcp/node_summary.hpp"

namespace voltune::pcp {

class PlotSummary {
 public:
  // True when it was recomputed.
  bool update(const PcpModel& model, const OutlierRule& rule);
  const OutlierReport& outliers() const { return report_; }
  const Band& wall() const { return wall_; }
  const std::vector<Band>& outlier_bands() const { return bands_; }  // same order as outliers().outliers
  std::uint64_t revision() const { return revision_; }               // changes with every recomputation
  double last_ms() const { return last_ms_; }

 private:
  OutlierReport report_;
  Band wall_;
  std::vector<Band> bands_;
  OutlierRule rule_;
  bool have_ = false;
  std::uint64_t seen_ = 0, revision_ = 0;
  double last_ms_ = 0.0;
};

}  // namespace voltune::pcp
