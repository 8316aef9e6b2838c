#include "common/quality_model.hpp"

#include <algorithm>
#include <cmath>

namespace voltune {

namespace {

constexpr std::size_t kWindow = 64;
constexpr double kForgetting = 0.95;  // weight of a frame k frames old
// The prior counts as this many frames at the feature's typical size.
constexpr double kPriorFrames = 4.0;

// Solves A x = b (n small, A symmetric positive definite); A, b overwritten.
std::vector<double> solve(std::vector<std::vector<double>> a, std::vector<double> b) {
  const std::size_t n = b.size();
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t p = i;
    for (std::size_t r = i + 1; r < n; ++r) {
      if (std::abs(a[r][i]) > std::abs(a[p][i])) p = r;
    }
    std::swap(a[i], a[p]);
    std::swap(b[i], b[p]);
    if (std::abs(a[i][i]) < 1e-300) continue;
    for (std::size_t r = i + 1; r < n; ++r) {
      const double m = a[r][i] / a[i][i];
      for (std::size_t c = i; c < n; ++c) a[r][c] -= m * a[i][c];
      b[r] -= m * b[i];
    }
  }
  std::vector<double> x(n, 0.0);
  for (std::size_t i = n; i-- > 0;) {
    double s = b[i];
    for (std::size_t c = i + 1; c < n; ++c) s -= a[i][c] * x[c];
    x[i] = std::abs(a[i][i]) < 1e-300 ? 0.0 : s / a[i][i];
  }
  return x;
}

}  // namespace

QualityModel::QualityModel(double reference_sample_dist, std::size_t toggles, QualityPrior prior)
    : reference_sample_dist_(reference_sample_dist) {
  prior_ = {prior.sample_dist, prior.image_factor};
  prior_.resize(2 + toggles, prior.toggle);
  coefficients_ = prior_;
}

std::vector<double> QualityModel::features(double s, double f, const std::vector<bool>& flipped) const {
  std::vector<double> x{std::pow(std::max(0.0, s / reference_sample_dist_ - 1.0), 1.5),
                        std::pow(std::max(0.0, f - 1.0), 1.5)};
  for (bool b : flipped) x.push_back(b ? 1.0 : 0.0);
  x.resize(prior_.size(), 0.0);
  return x;
}

double QualityModel::loss(std::span<const double> x) const {
  double l = 0.0;
  for (std::size_t k = 0; k < coefficients_.size() && k < x.size(); ++k) l += coefficients_[k] * x[k];
  return l;
}

void QualityModel::observe(std::span<const double> x, double mssim) {
  if (!std::isfinite(mssim) || x.size() != prior_.size()) return;
  samples_.push_back({std::vector<double>(x.begin(), x.end()), std::max(0.0, 1.0 - mssim)});
  while (samples_.size() > kWindow) samples_.pop_front();
  refit();
}

// Ridge towards the prior: min Σ w (c·x - L)² + Σ_k λ_k (c_k - prior_k)²,
// λ_k = kPriorFrames · (the feature's typical size)², then each coefficient
// kept at >= 10 % of its prior: a knob whose cost the frames cannot resolve
// (the controller rarely moved it) must not look free.
void QualityModel::refit() {
  const std::size_t n = prior_.size();
  const std::vector<double> typical = [&] {
    std::vector<double> t{std::pow(3.0, 1.5), 1.0};  // sampleDist 2 over 0.5, imageFactor 2
    t.resize(n, 1.0);
    return t;
  }();
  std::vector<std::vector<double>> a(n, std::vector<double>(n, 0.0));
  std::vector<double> b(n, 0.0);
  double w = 1.0;
  for (auto it = samples_.rbegin(); it != samples_.rend(); ++it, w *= kForgetting) {
    for (std::size_t i = 0; i < n; ++i) {
      b[i] += w * it->x[i] * it->loss;
      for (std::size_t j = 0; j < n; ++j) a[i][j] += w * it->x[i] * it->x[j];
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    const double lambda = kPriorFrames * typical[k] * typical[k];
    a[k][k] += lambda;
    b[k] += lambda * prior_[k];
  }
  coefficients_ = solve(std::move(a), std::move(b));
  for (std::size_t k = 0; k < n; ++k) coefficients_[k] = std::max(coefficients_[k], 0.1 * prior_[k]);
}

}  // namespace voltune
