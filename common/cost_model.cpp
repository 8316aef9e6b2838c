#include "common/cost_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

namespace voltune {

// The fit. Four unknowns, a window of a few dozen frames: the non-negative
// least-squares problem is solved exactly by enumerating the 15 supports
// (which coefficients may be non-zero), solving each by Householder QR on
// unit-norm columns, and keeping the feasible ones (all >= 0): the NNLS
// optimum is the least-squares solution on its own support, so it is among
// them. Cheaper and simpler to get right than an active-set loop, and exact,
// which the tests check to 1e-9.
//
// Rows are relative, (prediction - t) / t, because the error that matters
// (and the one reported) is relative, and frames range from milliseconds to
// seconds: absolute residuals would let the slowest frames decide everything.
// Old frames are down-weighted geometrically (options.forgetting): this
// machine's speed drifts by 2x between runs (docs/study.md), so a plain
// recursive least squares over all history would lag it.
//
// Among the feasible supports the choice is by BIC (n ln(RSS/n) + k ln n),
// not the smallest residual: a window often holds a single setting seen from
// a moving camera, whose four features are nearly collinear, and the
// smallest residual then fits noise with wild coefficients that extrapolate
// badly to the next sampleDist step. A support without the per-iteration
// term pays one extra parameter: when the window cannot tell the terms
// apart, the model falls back to time proportional to the work, the
// multiplicative model docs/study.md measured the counts to follow.
//
// The model (CostModel, not fit_cost) is robust to the heavy tail of this
// machine's frame times (a frame slowed 10x by another job, or by a pipeline
// compiled for a new toggle): after the first fit, frames more than
// outlier_sigmas robust standard deviations off (scale from the median
// absolute relative residual, which the outliers cannot inflate) are left
// out and the fit repeated once. On the measured runs this took the median
// error on unchanged frames from 26 % to the values in docs/study.md.
namespace {

constexpr int kTerms = 4;  // iterations, non_empty, pixels, fixed

std::array<double, kTerms> features(const CostCounts& c) { return {c.iterations, c.non_empty, c.pixels, 1.0}; }

bool finite_non_negative(double v) { return std::isfinite(v) && v >= 0.0; }

// Least squares min |A x - b| over the columns in `cols` by Householder QR.
// nullopt when the columns are (numerically) dependent.
std::optional<std::vector<double>> least_squares(const std::vector<std::array<double, kTerms>>& a,
                                                 const std::vector<double>& b, const std::vector<int>& cols) {
  const std::size_t n = a.size(), k = cols.size();
  if (n < k) return std::nullopt;
  std::vector<std::vector<double>> m(k, std::vector<double>(n));  // column-major copy
  for (std::size_t j = 0; j < k; ++j) {
    for (std::size_t i = 0; i < n; ++i) m[j][i] = a[i][static_cast<std::size_t>(cols[j])];
  }
  std::vector<double> y = b;
  for (std::size_t j = 0; j < k; ++j) {
    double norm = 0.0;
    for (std::size_t i = j; i < n; ++i) norm += m[j][i] * m[j][i];
    norm = std::sqrt(norm);
    // The columns have unit norm: a small remainder means dependent columns.
    if (norm < 1e-10) return std::nullopt;
    const double alpha = m[j][j] > 0 ? -norm : norm;
    std::vector<double> v(n, 0.0);
    for (std::size_t i = j; i < n; ++i) v[i] = m[j][i];
    v[j] -= alpha;
    double vv = 0.0;
    for (std::size_t i = j; i < n; ++i) vv += v[i] * v[i];
    if (vv == 0.0) continue;  // already triangular
    auto reflect = [&](std::vector<double>& col) {
      double d = 0.0;
      for (std::size_t i = j; i < n; ++i) d += v[i] * col[i];
      const double s = 2.0 * d / vv;
      for (std::size_t i = j; i < n; ++i) col[i] -= s * v[i];
    };
    for (std::size_t jj = j; jj < k; ++jj) reflect(m[jj]);
    reflect(y);
  }
  std::vector<double> x(k, 0.0);
  for (std::size_t jj = k; jj-- > 0;) {
    double s = y[jj];
    for (std::size_t c = jj + 1; c < k; ++c) s -= m[c][jj] * x[c];
    x[jj] = s / m[jj][jj];
  }
  return x;
}

}  // namespace

Result<CostFit> fit_cost(std::span<const CostSample> samples) {
  if (samples.empty()) return make_error("cost fit: no samples");
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const CostSample& s = samples[i];
    const std::string at = "cost fit: sample " + std::to_string(i) + ": ";
    if (!finite_non_negative(s.counts.iterations) || !finite_non_negative(s.counts.non_empty) ||
        !finite_non_negative(s.counts.pixels)) {
      return make_error(at + "counts must be finite and >= 0");
    }
    if (!(std::isfinite(s.ms) && s.ms > 0.0)) return make_error(at + "time must be finite and > 0 ms");
    if (!(std::isfinite(s.weight) && s.weight > 0.0)) return make_error(at + "weight must be finite and > 0");
  }
  const std::size_t n = samples.size();
  // Relative, weighted rows: sqrt(w) x / t against sqrt(w).
  std::vector<std::array<double, kTerms>> a(n);
  std::vector<double> b(n);
  double total_weight = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = std::sqrt(samples[i].weight);
    const auto x = features(samples[i].counts);
    for (int j = 0; j < kTerms; ++j) a[i][static_cast<std::size_t>(j)] = r * x[static_cast<std::size_t>(j)] / samples[i].ms;
    b[i] = r;
    total_weight += samples[i].weight;
  }
  std::array<double, kTerms> scale{};
  for (int j = 0; j < kTerms; ++j) {
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) s += a[i][static_cast<std::size_t>(j)] * a[i][static_cast<std::size_t>(j)];
    scale[static_cast<std::size_t>(j)] = std::sqrt(s);
    if (s > 0.0) {
      for (std::size_t i = 0; i < n; ++i) a[i][static_cast<std::size_t>(j)] /= scale[static_cast<std::size_t>(j)];
    }
  }
  const double ln_n = std::log(static_cast<double>(n));
  constexpr double kFloor = 1e-20;  // mean squared relative residual treated as exact
  std::optional<CostFit> best;
  double best_score = std::numeric_limits<double>::infinity();
  for (int mask = 1; mask < (1 << kTerms); ++mask) {
    std::vector<int> cols;
    for (int j = 0; j < kTerms; ++j) {
      if ((mask & (1 << j)) != 0) cols.push_back(j);
    }
    bool usable = true;
    for (int j : cols) usable = usable && scale[static_cast<std::size_t>(j)] > 0.0;
    if (!usable) continue;
    const auto x = least_squares(a, b, cols);
    if (!x) continue;
    bool feasible = true;
    for (double v : *x) feasible = feasible && v >= 0.0;
    if (!feasible) continue;
    std::array<double, kTerms> beta{};
    for (std::size_t c = 0; c < cols.size(); ++c) {
      beta[static_cast<std::size_t>(cols[c])] = (*x)[c] / scale[static_cast<std::size_t>(cols[c])];
    }
    const CostCoefficients coef{beta[0], beta[1], beta[2], beta[3]};
    double rss = 0.0;
    for (const CostSample& s : samples) {
      const double e = (coef.predict(s.counts) - s.ms) / s.ms;
      rss += s.weight * e * e;
    }
    const double k = static_cast<double>(cols.size()) + ((mask & 1) == 0 ? 1.0 : 0.0);
    const double score = static_cast<double>(n) * std::log(std::max(rss / total_weight, kFloor)) + k * ln_n;
    if (score < best_score) {
      best_score = score;
      best = CostFit{coef, static_cast<int>(cols.size()), std::sqrt(rss / total_weight), n};
    }
  }
  // The fixed-cost-only support is always feasible (every row is positive).
  if (!best) return make_error("cost fit: no feasible model");
  return *best;
}

Result<CostSample> cost_sample(const MetricRecord& r) {
  if (!r.iterations || !r.non_empty) return make_error("no counters (iterations, non_empty)");
  const double pixels = static_cast<double>(r.lowres.width) * r.lowres.height;
  if (!(pixels > 0.0)) return make_error("no low-resolution pixels");
  const double t = r.time_ms ? *r.time_ms : r.frame_ms;
  if (!(std::isfinite(t) && t > 0.0)) return make_error("time must be finite and > 0 ms");
  if (!(r.params.sample_dist > 0.0) || !(r.params.image_factor > 0.0)) {
    return make_error("sampleDist and imageFactor must be > 0");
  }
  CostSample s;
  s.counts = {static_cast<double>(*r.iterations), static_cast<double>(*r.non_empty), pixels};
  s.ms = t;
  return s;
}

std::string cost_toggle_key(const RenderParams& params) {
  nlohmann::json j = params.to_json();
  j.erase("sampleDist");
  j.erase("imageFactor");
  return j.dump();
}

Status CostModel::observe(const MetricRecord& record) {
  auto sample = cost_sample(record);
  if (!sample) {
    ++ignored_;
    return sample.error();
  }
  Frame f{*sample, record.params, observed_++};
  Toggles& t = toggles_[cost_toggle_key(record.params)];
  t.frames.push_back(f);
  while (t.frames.size() > options_.window) t.frames.pop_front();
  refit(t);
  latest_ = f;
  all_fit_ = fit_all();
  return ok_status();
}

void CostModel::refit(Toggles& t) const {
  if (t.frames.size() < options_.min_fit_frames) {
    t.fit.reset();
    return;
  }
  std::vector<CostSample> samples;
  const std::uint64_t newest = t.frames.back().order;
  for (const Frame& f : t.frames) {
    CostSample s = f.sample;
    s.weight = std::pow(options_.forgetting, static_cast<double>(newest - f.order));
    samples.push_back(s);
  }
  t.fit = robust_fit(std::move(samples));
}

std::optional<CostFit> CostModel::robust_fit(std::vector<CostSample> samples) const {
  auto fit = fit_cost(samples);
  if (!fit) return std::nullopt;
  if (!(options_.outlier_sigmas > 0.0) || samples.size() <= options_.min_fit_frames) return *fit;
  std::vector<double> abs_res;
  for (const CostSample& s : samples) abs_res.push_back(std::abs(fit->coefficients.predict(s.counts) - s.ms) / s.ms);
  std::vector<double> sorted = abs_res;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const double sigma = 1.4826 * sorted[sorted.size() / 2];
  if (!(sigma > 0.0)) return *fit;
  std::vector<CostSample> kept;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (abs_res[i] <= options_.outlier_sigmas * sigma) kept.push_back(samples[i]);
  }
  if (kept.size() == samples.size() || kept.size() < options_.min_fit_frames) return *fit;
  auto again = fit_cost(kept);
  if (!again) return *fit;
  return *again;
}

std::optional<CostFit> CostModel::fit_all() const {
  // The newest `window` frames over every toggle state.
  std::vector<const Frame*> frames;
  for (const auto& [key, t] : toggles_) {
    for (const Frame& f : t.frames) frames.push_back(&f);
  }
  std::sort(frames.begin(), frames.end(), [](const Frame* x, const Frame* y) { return x->order > y->order; });
  if (frames.size() > options_.window) frames.resize(options_.window);
  if (frames.empty()) return std::nullopt;
  std::vector<CostSample> samples;
  const std::uint64_t newest = frames.front()->order;
  for (const Frame* f : frames) {
    CostSample s = f->sample;
    s.weight = std::pow(options_.forgetting, static_cast<double>(newest - f->order));
    samples.push_back(s);
  }
  return robust_fit(std::move(samples));
}

std::optional<CostFit> CostModel::fit_for(const RenderParams& params) const {
  const auto it = toggles_.find(cost_toggle_key(params));
  if (it != toggles_.end() && it->second.fit) return it->second.fit;
  return all_fit_;
}

std::optional<CostCounts> CostModel::predict_counts(const RenderParams& params, const TileView& view,
                                                    std::string* from) const {
  if (!latest_) return std::nullopt;
  const Frame* anchor = &*latest_;
  std::string source = "other toggles";
  const auto it = toggles_.find(cost_toggle_key(params));
  if (it != toggles_.end() && !it->second.frames.empty()) {
    anchor = &it->second.frames.back();
    source = "same toggles";
  }
  if (!(params.sample_dist > 0.0) || !(params.image_factor > 0.0)) return std::nullopt;
  // docs/study.md: the counted work is multiplicative in sampleDist and
  // imageFactor (to 0.01 %): samples ∝ 1 / sampleDist per ray, rays ∝ 1 / f².
  const double f_ratio = anchor->params.image_factor / params.image_factor;
  const double scale = (anchor->params.sample_dist / params.sample_dist) * f_ratio * f_ratio;
  const LowResGrid g = low_res_grid(view, params.image_factor);
  CostCounts c;
  c.iterations = anchor->sample.counts.iterations * scale;
  c.non_empty = anchor->sample.counts.non_empty * scale;
  c.pixels = static_cast<double>(g.width) * g.height;
  if (from != nullptr) *from = source;
  return c;
}

std::optional<CostPrediction> CostModel::predict(const RenderParams& params, const TileView& view) const {
  const auto fit = fit_for(params);
  if (!fit) return std::nullopt;
  CostPrediction p;
  const auto counts = predict_counts(params, view, &p.counts_from);
  if (!counts) return std::nullopt;
  p.counts = *counts;
  p.ms = fit->coefficients.predict(*counts);
  p.fit_samples = fit->samples;
  return p;
}

}  // namespace voltune
