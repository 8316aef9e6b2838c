#pragma once
// The two published rules the voltune controller is compared with, in the
// same harness (common/budget_controller.hpp). Both react once per new
// complete wall frame to its slowest node's time; neither predicts.
//
// VTK (vtkGPUVolumeRayCastMapper::ComputeReductionFactor, with
// AutoAdjustSampleDistances on): the reduction factor RF is the share of
// the full-quality time allowed,
//     new = allocated / (measured / RF_old),  RF = (new + RF_old) / 2,
// clamped to 1 and snapped down to {0.1, 0.2, 0.5, 1}, then 1/RF clamped to
// [MinimumImageSampleDistance 1, MaximumImageSampleDistance 10]. VTK's
// OpenGL mapper divides the sample distance by RF and keeps the image size,
// so here: sampleDist = base sampleDist / RF, imageFactor = base imageFactor.
//
// Equalizer (eq::server::DFREqualizer, damping 0.5): the zoom (linear image
// resolution, 1 = full) follows the frame rate,
//     zoom *= (sqrt(fps / target_fps) - 1) * damping + 1
//           = (sqrt(budget / measured) - 1) * damping + 1,
// clamped to [1 / max_image_factor, 1]; here imageFactor = base imageFactor /
// zoom and sampleDist = base sampleDist.
#include "common/budget_controller.hpp"

namespace voltune {

// One step of VTK's rule: the next reduction factor (one of 0.1, 0.2, 0.5, 1).
double vtk_reduction_factor(double old_factor, double allocated_ms, double measured_ms);
// One step of Equalizer's rule: the next zoom, before clamping.
double dfr_zoom(double old_zoom, double budget_ms, double measured_ms, double damping = 0.5);

class VtkController final : public BudgetController {
 public:
  using BudgetController::BudgetController;
  ControllerKind kind() const override { return ControllerKind::Vtk; }
  RenderParams choose(const ControlRequest& request) override;
  double reduction_factor() const { return factor_; }

 private:
  double factor_ = 1.0;  // VTK starts at full quality
};

class DfrController final : public BudgetController {
 public:
  using BudgetController::BudgetController;
  ControllerKind kind() const override { return ControllerKind::Dfr; }
  RenderParams choose(const ControlRequest& request) override;
  double zoom() const { return zoom_; }

 private:
  double zoom_ = 1.0;
};

}  // namespace voltune
