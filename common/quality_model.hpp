#pragma once
// The voltune controller's expected image quality of a setting: the loss
// 1 - MS-SSIM against the reference, modelled as additive per knob,
//
//   loss ≈ a·max(0, s/s_ref - 1)^1.5 + b·(f - 1)^1.5 + Σ_g c_g·[toggle g flipped]
//
// (s sampleDist, s_ref the reference's, f imageFactor, g the controlled
// toggles, flipped = not in the session's own state). The prior a, b comes
// from the jet sweep of docs/study.md (section "A live controller"); records
// that carry MS-SSIM refit a, b, c online by ridge regression towards the
// prior (recent frames weigh more), so the scale follows the view and the
// ratio the measurements. Only the ranking of settings matters to the
// controller.
#include <cstddef>
#include <deque>
#include <span>
#include <vector>

namespace voltune {

struct QualityPrior {
  double sample_dist = 1.13e-4;   // a
  double image_factor = 9.2e-4;   // b
  double toggle = 1.0e-3;         // each c_g before it is measured
};

class QualityModel {
 public:
  QualityModel(double reference_sample_dist, std::size_t toggles, QualityPrior prior = {});

  // The model's features of a setting (toggles_flipped: one flag per toggle).
  std::vector<double> features(double sample_dist, double image_factor, const std::vector<bool>& toggles_flipped) const;
  double loss(std::span<const double> features) const;
  // A measured frame: its features and MS-SSIM; refits.
  void observe(std::span<const double> features, double mssim);
  std::span<const double> coefficients() const { return coefficients_; }
  std::size_t observations() const { return samples_.size(); }

 private:
  void refit();
  double reference_sample_dist_;
  std::vector<double> prior_, coefficients_;
  struct Sample {
    std::vector<double> x;
    double loss;
  };
  std::deque<Sample> samples_;  // newest last, at most 64
};

}  // namespace voltune
