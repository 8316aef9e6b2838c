// The tuner on synthetic cost/quality models (no wall): it must find the
// optimum the brute force over the grid finds, with fewer measurements, and
// report how well the multiplicative model predicted.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "head/study/tuner.hpp"

using namespace voltune;
using namespace voltune::tune;
using Approx = Catch::Detail::Approx;

namespace {

// Time falls with sampleDist (fewer samples) and imageFactor (fewer rays);
// ERT makes it faster and costs a little quality. `interaction` breaks the
// multiplicativity: t *= 1 + interaction * (s - 0.5) * (f - 1).
struct Model {
  std::vector<double> view_cost = {400.0, 650.0};   // reference-ish cost per view at s = 0.5, f = 1
  std::vector<double> view_detail = {1.0, 1.6};     // how fast quality falls per view
  double interaction = 0.0;
  double reference_factor = 2.5;                    // the reference is slower (no ERT/ESS)
  std::map<std::string, int> calls;                 // label -> measurements

  double time(std::size_t v, const RenderParams& s) const {
    double t = view_cost[v] * (0.5 / s.sample_dist) * (1.0 / (s.image_factor * s.image_factor));
    if (!s.ert) t *= 1.4;
    t *= 1.0 + interaction * (s.sample_dist - 0.5) * (s.image_factor - 1.0);
    return t;
  }
  double mssim(std::size_t v, const RenderParams& s) const {
    // Curved, with incommensurable coefficients: no two settings tie.
    double loss = view_detail[v] * (0.0113 * std::pow(s.sample_dist - 0.5, 1.2) +
                                    0.0231 * std::pow(s.image_factor - 1.0, 1.1));
    if (s.ert) loss += 0.001;
    return 1.0 - loss;
  }
  double psnr(std::size_t v, const RenderParams& s) const { return 50.0 + 10.0 * std::log10(1e-6 + 1.0 - mssim(v, s)) * -1.0; }

  MeasureFn fn() {
    return [this](std::size_t v, const std::optional<RenderParams>& s) -> Result<Measurement> {
      if (!s) {
        return Measurement{view_cost[v] * reference_factor, std::numeric_limits<double>::infinity(), 1.0, 3};
      }
      ++calls[params_label(*s) + "@" + std::to_string(v)];
      return Measurement{time(v, *s), psnr(v, *s), mssim(v, *s), 3};
    };
  }
};

struct Best {
  bool found = false;
  RenderParams s;
  double q = -1.0;
  double t = 0.0;
};

Best brute_force(const Model& m, const Space& space, double budget, Metric metric) {
  Best best;
  for (const RenderParams& g : sweep::toggle_combinations(space.base, space.toggles)) {
    for (double sd : space.sample_dists) {
      for (double f : space.image_factors) {
        RenderParams s = g;
        s.sample_dist = sd;
        s.image_factor = f;
        double worst_t = 0.0, worst_q = std::numeric_limits<double>::infinity();
        for (std::size_t v = 0; v < m.view_cost.size(); ++v) {
          worst_t = std::max(worst_t, m.time(v, s));
          worst_q = std::min(worst_q, metric == Metric::Mssim ? m.mssim(v, s) : m.psnr(v, s));
        }
        if (worst_t <= budget && (!best.found || worst_q > best.q)) best = {true, s, worst_q, worst_t};
      }
    }
  }
  return best;
}

Space grid_space() {
  Space space;
  space.sample_dists = {0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0};
  space.image_factors = {1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0};
  return space;
}

Options options_for(const Model& m, double budget, Metric metric = Metric::Mssim) {
  Options o;
  o.budget_ms = budget;
  o.metric = metric;
  o.views = m.view_cost.size();
  return o;
}

}  // namespace

TEST_CASE("tuner finds the known optimum of a multiplicative model with few measurements", "[head.tuner]") {
  Model model;
  const Space space = grid_space();
  for (double budget : {20.0, 50.0, 90.0, 160.0, 400.0, 700.0}) {
    INFO("budget " << budget);
    const Best best = brute_force(model, space, budget, Metric::Mssim);
    REQUIRE(best.found);
    auto r = run_tuner(space, options_for(model, budget), model.fn());
    REQUIRE(r);
    CHECK(r->found);
    CHECK(r->feasible);
    CHECK(r->verified);
    CHECK(same_params(r->choice, best.s));
    CHECK(r->worst_quality == Approx(best.q));
    CHECK(r->worst_time_ms <= budget);
    CHECK(r->required_speedup == Approx(650.0 * 2.5 / budget));
    CHECK(r->achieved_speedup == Approx(650.0 * 2.5 / r->worst_time_ms));
    CHECK(r->per_view.size() == 2);
    // Far fewer measurements than the 2 x (1 + 49) of the full grid.
    CHECK(r->full_grid_evaluations == 100);
    CHECK(r->full_grid_frames == 2 * (3 + 49 * 3));
    CHECK(r->evaluations < 40);
    CHECK(r->frames == 3 * r->evaluations);
    // The model is exact here.
    CHECK(r->check.max_abs_rel_error < 1e-9);
  }
}

TEST_CASE("tuner measures a (view, setting) at most once besides the verification", "[head.tuner]") {
  Model model;
  auto r = run_tuner(grid_space(), options_for(model, 90.0), model.fn());
  REQUIRE(r);
  for (const auto& [key, n] : model.calls) {
    INFO(key);
    CHECK(n <= 2);
  }
  std::size_t verify = 0;
  for (const auto& e : r->log) verify += e.phase == "verify";
  CHECK(verify == 2);
}

TEST_CASE("tuner finds the optimum when speedups are not multiplicative", "[head.tuner]") {
  Model model;
  model.interaction = 0.25;  // up to +240 % at s = 4, f = 4: far from multiplicative
  const Space space = grid_space();
  for (double budget : {30.0, 60.0, 120.0, 250.0}) {
    INFO("budget " << budget);
    const Best best = brute_force(model, space, budget, Metric::Mssim);
    REQUIRE(best.found);
    auto r = run_tuner(space, options_for(model, budget), model.fn());
    REQUIRE(r);
    CHECK(same_params(r->choice, best.s));
    CHECK(r->worst_quality == Approx(best.q));
    CHECK(r->check.points > 0);
    CHECK(r->check.max_abs_rel_error > 0.01);  // and it says so
    CHECK(r->check.median_rel_error > 0.0);    // the model is optimistic here
  }
}

TEST_CASE("tuner searches toggles and the PSNR metric", "[head.tuner]") {
  Model model;
  Space space = grid_space();
  space.toggles = {find_param("ert")};
  for (Metric metric : {Metric::Mssim, Metric::Psnr}) {
    for (double budget : {40.0, 100.0, 300.0}) {
      INFO("budget " << budget << " metric " << to_string(metric));
      const Best best = brute_force(model, space, budget, metric);
      REQUIRE(best.found);
      auto r = run_tuner(space, options_for(model, budget, metric), model.fn());
      REQUIRE(r);
      CHECK(same_params(r->choice, best.s));
      CHECK(r->worst_quality == Approx(best.q));
      CHECK(r->full_grid_evaluations == 2 * (1 + 98));
      CHECK(r->evaluations < r->full_grid_evaluations / 2);
    }
  }
}

TEST_CASE("tuner reports the fastest setting when nothing meets the budget", "[head.tuner]") {
  Model model;
  auto r = run_tuner(grid_space(), options_for(model, 1.0), model.fn());
  REQUIRE(r);
  CHECK_FALSE(r->found);
  CHECK_FALSE(r->feasible);
  CHECK(r->choice.sample_dist == 4.0);
  CHECK(r->choice.image_factor == 4.0);
  CHECK(r->per_view.size() == 2);
  CHECK_FALSE(r->note.empty());
}

TEST_CASE("tuner: a choice that misses the budget at verification is replaced", "[head.tuner]") {
  // The measurement of one setting is noisy: the first time it looks within
  // budget, at verification it does not.
  Model model;
  const Space space = grid_space();
  const double budget = 90.0;
  const Best best = brute_force(model, space, budget, Metric::Mssim);
  std::map<std::string, int> seen;
  MeasureFn inner = model.fn();
  MeasureFn noisy = [&](std::size_t v, const std::optional<RenderParams>& s) -> Result<Measurement> {
    auto m = inner(v, s);
    if (s && same_params(*s, best.s) && seen[params_label(*s) + std::to_string(v)]++ > 0) {
      m->time_ms = budget * 1.2;
    }
    return m;
  };
  auto r = run_tuner(space, options_for(model, budget), noisy);
  REQUIRE(r);
  CHECK(r->feasible);
  CHECK(r->verified);
  CHECK_FALSE(same_params(r->choice, best.s));
  CHECK(r->worst_time_ms <= budget);
  // The runner-up of the brute force without the failed point.
  double second = -1.0;
  for (double sd : space.sample_dists) {
    for (double f : space.image_factors) {
      RenderParams s;
      s.sample_dist = sd;
      s.image_factor = f;
      if (same_params(s, best.s)) continue;
      if (std::max(model.time(0, s), model.time(1, s)) <= budget) second = std::max(second, std::min(model.mssim(0, s), model.mssim(1, s)));
    }
  }
  CHECK(r->worst_quality == Approx(second));
}

TEST_CASE("tuner: one slow measurement just over the budget is measured again", "[head.tuner]") {
  // Interference slows the first measurement of the optimum by 10 % (over
  // budget); the recheck finds it within budget.
  Model model;
  const Space space = grid_space();
  const double budget = 90.0;
  const Best best = brute_force(model, space, budget, Metric::Mssim);
  std::map<std::string, int> seen;
  MeasureFn inner = model.fn();
  MeasureFn spiky = [&](std::size_t v, const std::optional<RenderParams>& s) -> Result<Measurement> {
    auto m = inner(v, s);
    if (s && same_params(*s, best.s) && seen[std::to_string(v)]++ == 0) m->time_ms = budget * 1.1;
    return m;
  };
  auto r = run_tuner(space, options_for(model, budget), spiky);
  REQUIRE(r);
  CHECK(same_params(r->choice, best.s));
  std::size_t rechecks = 0;
  for (const auto& e : r->log) rechecks += e.phase == "recheck";
  CHECK(rechecks >= 1);

  // Without rechecks the spike rules it out.
  seen.clear();
  Options no_recheck = options_for(model, budget);
  no_recheck.recheck_margin = 0.0;
  auto worse = run_tuner(space, no_recheck, spiky);
  REQUIRE(worse);
  CHECK_FALSE(same_params(worse->choice, best.s));
  CHECK(worse->worst_quality < best.q);
}

TEST_CASE("tuner: a choice whose every verification misses the budget is reported unverified", "[head.tuner]") {
  // The wall gets three times slower after the first measurement of each point.
  Model model;
  std::map<std::string, int> seen;
  MeasureFn inner = model.fn();
  MeasureFn drifting = [&](std::size_t v, const std::optional<RenderParams>& s) -> Result<Measurement> {
    auto m = inner(v, s);
    if (s && seen[params_label(*s) + "@" + std::to_string(v)]++ > 0) m->time_ms *= 3.0;
    return m;
  };
  Options o = options_for(model, 90.0);
  o.recheck_margin = 0.0;
  auto r = run_tuner(grid_space(), o, drifting);
  REQUIRE(r);
  CHECK(r->found);
  CHECK_FALSE(r->feasible);
  CHECK_FALSE(r->verified);
  CHECK(r->note.find("not verified") != std::string::npos);
  std::size_t verify = 0;
  for (const auto& e : r->log) verify += e.phase == "verify";
  CHECK(verify == 3 * 2);  // max_verifications candidates on both views
}

TEST_CASE("tuner: progress callback sees every measurement and can cancel", "[head.tuner]") {
  Model model;
  std::size_t calls = 0;
  auto r = run_tuner(grid_space(), options_for(model, 90.0), model.fn(), [&](const Progress& p) {
    ++calls;
    CHECK(p.evaluations == calls);
    CHECK(p.estimated_evaluations >= p.evaluations);
    return calls < 5;
  });
  REQUIRE(r);
  CHECK(r->cancelled);
  CHECK(r->evaluations == 5);
}

TEST_CASE("tuner: measurement errors stop the search", "[head.tuner]") {
  MeasureFn failing = [](std::size_t, const std::optional<RenderParams>&) -> Result<Measurement> {
    return make_error("node 'left' lost");
  };
  Options o;
  o.views = 2;
  auto r = run_tuner(grid_space(), o, failing);
  REQUIRE_FALSE(r);
  CHECK(r.error().message == "node 'left' lost");
  Space empty;
  CHECK_FALSE(run_tuner(empty, o, failing));
}

TEST_CASE("model_check: relative errors of predictions", "[head.tuner]") {
  const ModelCheck c = model_check({{100.0, 110.0}, {100.0, 90.0}, {50.0, 50.0}, {0.0, 3.0}});
  CHECK(c.points == 3);
  CHECK(c.median_abs_rel_error == Approx(0.1));
  CHECK(c.max_abs_rel_error == Approx(0.1));
  CHECK(c.median_rel_error == Approx(0.0).margin(1e-12));
}
