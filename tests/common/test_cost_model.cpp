// The per-node cost model (common/cost_model.hpp): the fit on synthetic
// frames, the predicted counts of settings not yet rendered, and bad input.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "common/cost_model.hpp"

using namespace voltune;

namespace {

const CostCoefficients kTruth{2.0e-6, 5.0e-6, 1.0e-4, 3.0};

// Counts spread over two orders of magnitude, not collinear.
std::vector<CostSample> synthetic(const CostCoefficients& truth, std::size_t n, double noise, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> e(0.0, 1.0);
  std::vector<CostSample> out;
  for (std::size_t i = 0; i < n; ++i) {
    CostSample s;
    s.counts.iterations = 1e5 + 5e7 * u(rng);
    s.counts.non_empty = s.counts.iterations * (0.05 + 0.5 * u(rng));
    s.counts.pixels = 1e3 + 1e5 * u(rng);
    s.ms = truth.predict(s.counts) * (1.0 + noise * e(rng));
    out.push_back(s);
  }
  return out;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

MetricRecord frame(double sample_dist, double image_factor, double time_ms, double iterations = 4e6,
                   double non_empty = 1e6) {
  MetricRecord r;
  r.node = "n0";
  r.view = {240, 410, {0, 0, 240, 410}};
  r.params.sample_dist = sample_dist;
  r.params.image_factor = image_factor;
  r.lowres = low_res_grid(r.view, image_factor);
  r.iterations = static_cast<std::uint64_t>(iterations);
  r.non_empty = static_cast<std::uint64_t>(non_empty);
  r.time_ms = time_ms;
  r.frame_ms = time_ms + 1.0;
  return r;
}

}  // namespace

TEST_CASE("Cost fit recovers known coefficients exactly without noise", "[common.cost]") {
  const auto samples = synthetic(kTruth, 24, 0.0);
  const auto fit = fit_cost(samples);
  REQUIRE(fit.ok());
  CHECK(fit->terms == 4);
  CHECK(rel(fit->coefficients.per_iteration_ms, kTruth.per_iteration_ms) < 1e-9);
  CHECK(rel(fit->coefficients.per_non_empty_ms, kTruth.per_non_empty_ms) < 1e-9);
  CHECK(rel(fit->coefficients.per_pixel_ms, kTruth.per_pixel_ms) < 1e-9);
  CHECK(rel(fit->coefficients.fixed_ms, kTruth.fixed_ms) < 1e-9);
  CHECK(fit->rms_relative < 1e-12);

  // A coefficient that is truly 0 comes back as 0, not as a tiny negative or positive value.
  const CostCoefficients no_fixed{3e-6, 0.0, 2e-4, 0.0};
  const auto fit2 = fit_cost(synthetic(no_fixed, 24, 0.0));
  REQUIRE(fit2.ok());
  CHECK(fit2->coefficients.per_non_empty_ms == 0.0);
  CHECK(fit2->coefficients.fixed_ms == 0.0);
  CHECK(rel(fit2->coefficients.per_iteration_ms, no_fixed.per_iteration_ms) < 1e-9);
  CHECK(rel(fit2->coefficients.per_pixel_ms, no_fixed.per_pixel_ms) < 1e-9);
}

TEST_CASE("Cost fit with 5 % noise: coefficients within 20 %, predictions within 2 % on average", "[common.cost]") {
  // Tolerances: 400 frames of 5 % Gaussian relative noise; the fixed cost is
  // the least determined (it is ~3 % of a typical frame) and not checked.
  const auto samples = synthetic(kTruth, 400, 0.05, 11);
  const auto fit = fit_cost(samples);
  REQUIRE(fit.ok());
  CHECK(rel(fit->coefficients.per_iteration_ms, kTruth.per_iteration_ms) < 0.2);
  CHECK(rel(fit->coefficients.per_non_empty_ms, kTruth.per_non_empty_ms) < 0.2);
  CHECK(rel(fit->coefficients.per_pixel_ms, kTruth.per_pixel_ms) < 0.2);
  double err = 0.0;
  const auto clean = synthetic(kTruth, 100, 0.0, 12);
  for (const auto& s : clean) err += rel(fit->coefficients.predict(s.counts), s.ms);
  CHECK(err / static_cast<double>(clean.size()) < 0.02);
  CHECK(fit->rms_relative == Approx(0.05).epsilon(0.2));
}

TEST_CASE("Cost fit keeps every coefficient non-negative", "[common.cost]") {
  // The truth has a negative per-pixel cost (time still positive): the fit
  // must not follow it below 0.
  const CostCoefficients negative{4e-6, 1e-6, -2e-5, 10.0};
  for (double noise : {0.0, 0.1}) {
    INFO("noise " << noise);
    const auto fit = fit_cost(synthetic(negative, 60, noise, 3));
    REQUIRE(fit.ok());
    CHECK(fit->coefficients.per_iteration_ms >= 0.0);
    CHECK(fit->coefficients.per_non_empty_ms >= 0.0);
    CHECK(fit->coefficients.per_pixel_ms >= 0.0);
    CHECK(fit->coefficients.fixed_ms >= 0.0);
  }
  // Times that fall as the work grows: a fixed cost only, never a negative rate.
  std::vector<CostSample> odd;
  for (int i = 1; i <= 10; ++i) odd.push_back({{1e6 * i, 1e5 * i, 1e4}, 100.0 / i, 1.0});
  const auto fit = fit_cost(odd);
  REQUIRE(fit.ok());
  CHECK(fit->coefficients.per_iteration_ms >= 0.0);
  CHECK(fit->coefficients.per_non_empty_ms >= 0.0);
  CHECK(fit->coefficients.per_pixel_ms >= 0.0);
  CHECK(fit->coefficients.fixed_ms >= 0.0);
}

TEST_CASE("Cost fit refuses bad samples with a reason", "[common.cost]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(fit_cost({}).ok());
  struct Case {
    CostSample s;
    const char* why;
  };
  const Case cases[] = {
      {{{-1.0, 0.0, 10.0}, 5.0, 1.0}, "counts"},
      {{{nan, 0.0, 10.0}, 5.0, 1.0}, "counts"},
      {{{1.0, 0.0, std::numeric_limits<double>::infinity()}, 5.0, 1.0}, "counts"},
      {{{1.0, 0.0, 10.0}, 0.0, 1.0}, "time"},
      {{{1.0, 0.0, 10.0}, -3.0, 1.0}, "time"},
      {{{1.0, 0.0, 10.0}, nan, 1.0}, "time"},
      {{{1.0, 0.0, 10.0}, 5.0, 0.0}, "weight"},
  };
  for (const auto& c : cases) {
    std::vector<CostSample> samples = synthetic(kTruth, 5, 0.0);
    samples.push_back(c.s);
    const auto fit = fit_cost(samples);
    REQUIRE_FALSE(fit.ok());
    INFO(fit.error().message);
    CHECK(fit.error().message.find("sample 5") != std::string::npos);
    CHECK(fit.error().message.find(c.why) != std::string::npos);
  }
  // All-zero work is valid input (an empty view): only the fixed cost is fitted.
  std::vector<CostSample> empty_view(4, CostSample{{0.0, 0.0, 0.0}, 2.0, 1.0});
  const auto fit = fit_cost(empty_view);
  REQUIRE(fit.ok());
  CHECK(fit->coefficients.fixed_ms == Approx(2.0));
}

TEST_CASE("Cost model ignores records it cannot use, and says why", "[common.cost]") {
  CostModel model;
  MetricRecord no_counters = frame(1, 1, 10);
  no_counters.iterations.reset();
  const auto s1 = model.observe(no_counters);
  REQUIRE_FALSE(s1.ok());
  CHECK(s1.error().message.find("counters") != std::string::npos);

  MetricRecord zero_time = frame(1, 1, 0.0);
  const auto s2 = model.observe(zero_time);
  REQUIRE_FALSE(s2.ok());
  CHECK(s2.error().message.find("time") != std::string::npos);

  MetricRecord nan_time = frame(1, 1, std::numeric_limits<double>::quiet_NaN());
  CHECK_FALSE(model.observe(nan_time).ok());

  MetricRecord no_pixels = frame(1, 1, 10);
  no_pixels.lowres.width = 0;
  const auto s3 = model.observe(no_pixels);
  REQUIRE_FALSE(s3.ok());
  CHECK(s3.error().message.find("pixels") != std::string::npos);

  // Without GPU timestamps the frame time is used.
  MetricRecord no_timestamps = frame(1, 1, 10);
  no_timestamps.time_ms.reset();
  REQUIRE(cost_sample(no_timestamps).ok());
  CHECK(cost_sample(no_timestamps)->ms == 11.0);

  CHECK(model.frames_ignored() == 4);
  CHECK(model.frames_observed() == 0);
  CHECK_FALSE(model.predict(RenderParams{}, frame(1, 1, 1).view).has_value());
  RenderParams bad;
  bad.sample_dist = 0.0;
  CHECK_FALSE(model.predict(bad, frame(1, 1, 1).view).has_value());
}

TEST_CASE("Cost model predicts counts and times as the multiplicative model says", "[common.cost]") {
  // Time proportional to the work, measured at one setting only.
  CostModel model;
  for (int i = 0; i < 6; ++i) REQUIRE(model.observe(frame(1.0, 1.0, 40.0 * (1 + 0.01 * i), 4e6 * (1 + 0.01 * i), 1e6)).ok());
  const TileView view = frame(1, 1, 1).view;
  RenderParams p;
  p.sample_dist = 1.0;
  p.image_factor = 1.0;
  const auto base = model.predict(p, view);
  REQUIRE(base.has_value());
  CHECK(base->counts_from == "same toggles");
  CHECK(base->counts.iterations == Approx(4e6 * 1.05));

  p.sample_dist = 0.5;  // twice the samples per ray
  const auto finer = model.predict(p, view);
  REQUIRE(finer.has_value());
  CHECK(finer->counts.iterations == Approx(2 * 4e6 * 1.05));
  CHECK(finer->counts.non_empty == Approx(2e6));
  CHECK(finer->counts.pixels == base->counts.pixels);

  p.sample_dist = 1.0;
  p.image_factor = 2.0;  // a quarter of the rays; the pixels exactly the grid's
  const auto coarser = model.predict(p, view);
  REQUIRE(coarser.has_value());
  CHECK(coarser->counts.iterations == Approx(4e6 * 1.05 / 4));
  const LowResGrid g = low_res_grid(view, 2.0);
  CHECK(coarser->counts.pixels == static_cast<double>(g.width) * g.height);

  // Times follow: the fit of one setting is time ∝ iterations (the window cannot tell the terms apart).
  CHECK(finer->ms == Approx(2 * base->ms).epsilon(0.02));
  CHECK(coarser->ms == Approx(base->ms / 4).epsilon(0.05));

  // A toggle never seen: the latest counts, said so; once seen, its own.
  p.image_factor = 1.0;
  p.ert = false;
  const auto other = model.predict(p, view);
  REQUIRE(other.has_value());
  CHECK(other->counts_from == "other toggles");
  REQUIRE(model.observe([&] {
                MetricRecord r = frame(1.0, 1.0, 90.0, 9e6, 3e6);
                r.params.ert = false;
                return r;
              }())
              .ok());
  const auto own = model.predict(p, view);
  REQUIRE(own.has_value());
  CHECK(own->counts_from == "same toggles");
  CHECK(own->counts.iterations == Approx(9e6));
  // The ERT-on setting still predicts from its own latest frame.
  p.ert = true;
  CHECK(model.predict(p, view)->counts.iterations == Approx(4e6 * 1.05));
}

TEST_CASE("Cost model recovers a node's coefficients from frames of varied settings", "[common.cost]") {
  // Frames at a grid of settings, time exactly linear in the counts: after
  // the window fills, predictions of unseen settings are exact.
  CostModel model({.window = 32, .forgetting = 0.9, .min_fit_frames = 4});
  const double sds[] = {0.5, 1.0, 2.0, 4.0};
  const double fs[] = {1.0, 1.5, 2.0, 3.0};
  const TileView view = frame(1, 1, 1).view;
  for (int round = 0; round < 2; ++round) {
    for (double sd : sds) {
      for (double f : fs) {
        const double it = 8e6 / (sd * f * f), ne = 0.3 * it + 1e4 * sd;  // non_empty not collinear
        MetricRecord r = frame(sd, f, 1.0, it, ne);
        const double px = static_cast<double>(r.lowres.width) * r.lowres.height;
        r.time_ms = kTruth.predict({std::floor(it), std::floor(ne), px});
        REQUIRE(model.observe(r).ok());
      }
    }
  }
  const auto fit = model.fit_for(RenderParams{});
  REQUIRE(fit.has_value());
  CHECK(rel(fit->coefficients.per_iteration_ms, kTruth.per_iteration_ms) < 1e-6);
  CHECK(rel(fit->coefficients.per_pixel_ms, kTruth.per_pixel_ms) < 1e-6);
  CHECK(rel(fit->coefficients.fixed_ms, kTruth.fixed_ms) < 1e-6);
  RenderParams p;
  p.sample_dist = 0.75;
  p.image_factor = 1.25;
  const auto pred = model.predict(p, view);
  REQUIRE(pred.has_value());
  CHECK(pred->ms > 0.0);
  CHECK(std::isfinite(pred->ms));
}
