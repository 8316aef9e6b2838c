#include "head/pcp/plot_summary.hpp"

#include <chrono>

namespace voltune::pcp {

bool PlotSummary::update(const PcpModel& model, const OutlierRule& rule) {
  if (have_ && seen_ == model.revision() && rule == rule_) return false;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<AxisId> axes = model.visible_axes();
  report_ = find_outliers(model.history(), rule);
  wall_ = wall_band(model.history(), axes);
  bands_.clear();
  for (const auto& o : report_.outliers) bands_.push_back(node_band(model.history(), o.node, axes));
  rule_ = rule;
  have_ = true;
  seen_ = model.revision();
  ++revision_;
  last_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return true;
}

}  // namespace voltune::pcp
