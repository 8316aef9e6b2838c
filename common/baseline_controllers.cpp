#include "common/baseline_controllers.hpp"

#include <algorithm>
#include <cmath>

namespace voltune {

double vtk_reduction_factor(double old_factor, double allocated_ms, double measured_ms) {
  if (!(measured_ms > 0.0) || !(old_factor > 0.0)) return old_factor;
  const double full_time = measured_ms / old_factor;
  const double new_factor = allocated_ms / full_time;
  double f = std::min(1.0, (new_factor + old_factor) / 2.0);
  if (f < 0.2) f = 0.1;
  else if (f < 0.5) f = 0.2;
  else if (f < 1.0) f = 0.5;
  // 1/RF within [MinimumImageSampleDistance, MaximumImageSampleDistance] = [1, 10].
  return std::clamp(f, 0.1, 1.0);
}

double dfr_zoom(double old_zoom, double budget_ms, double measured_ms, double damping) {
  if (!(measured_ms > 0.0) || !(budget_ms > 0.0)) return old_zoom;
  // fps / target_fps = (1000 / measured) / (1000 / budget) = budget / measured.
  const double factor = (std::sqrt(budget_ms / measured_ms) - 1.0) * damping + 1.0;
  return old_zoom * factor;
}

RenderParams VtkController::choose(const ControlRequest& request) {
  if (auto frame = take_new_frame()) factor_ = vtk_reduction_factor(factor_, request.budget_ms, frame->slowest_ms);
  RenderParams p = request.base;
  p.sample_dist = std::min(request.base.sample_dist / factor_, find_param("sampleDist")->hi);
  return p;
}

RenderParams DfrController::choose(const ControlRequest& request) {
  if (auto frame = take_new_frame()) {
    const double lowest = request.base.image_factor / options_.max_image_factor;
    zoom_ = std::clamp(dfr_zoom(zoom_, request.budget_ms, frame->slowest_ms, options_.dfr_damping),
                       std::min(lowest, 1.0), 1.0);
  }
  RenderParams p = request.base;
  p.image_factor = std::clamp(request.base.image_factor / zoom_, 1.0, options_.max_image_factor);
  return p;
}

}  // namespace voltune
