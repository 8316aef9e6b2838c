// The frame-budget controllers (common/budget_controller.hpp) on synthetic
// record streams: a wall whose nodes' times are a known function of the
// setting, with seeded noise. No clock is read; every assert is on settings
// and counts.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "common/baseline_controllers.hpp"
#include "common/budget_controller.hpp"
#include "common/quality_model.hpp"
#include "common/voltune_controller.hpp"

using namespace voltune;

namespace {

// A node's time: per-sample work ∝ 1 / (sampleDist · imageFactor²) plus a
// fixed part; `scale` makes one node slower than the others.
double synthetic_ms(const RenderParams& p, double scale = 1.0) {
  const double work = 400.0 / (p.sample_dist * p.image_factor * p.image_factor);
  return scale * ((p.ert ? 1.0 : 1.8) * work + 5.0);
}

MetricRecord record(const std::string& node, std::uint64_t frame, const RenderParams& p, double ms,
                    std::optional<double> mssim = std::nullopt) {
  MetricRecord r;
  r.node = node;
  r.frame_id = frame;
  r.params = p;
  r.time_ms = ms;
  r.frame_ms = ms + 1.0;
  r.view = {240, 410, {0, 0, 240, 410}};
  r.mssim = mssim;
  return r;
}

// Runs `frames` frames of a two-node wall (node b 1.5x slower) under
// `controller`; the predictor is exact, the measured times carry relative
// Gaussian noise. Returns every wall frame with its budget.
struct Sim {
  BudgetController& controller;
  RenderParams base;
  double noise = 0.0;
  unsigned seed = 1;
  std::vector<ControlledFrame> frames;
  std::uint64_t next_frame = 1;

  void run(int n, double budget) {
    std::mt19937 rng(seed + static_cast<unsigned>(next_frame));
    std::normal_distribution<double> e(0.0, 1.0);
    for (int i = 0; i < n; ++i) {
      // Like the cost model: nothing to predict from before the first frame.
      const bool seen = !frames.empty();
      ControlRequest req{base, budget, [seen](const RenderParams& p) {
                           return seen ? std::optional<double>(synthetic_ms(p, 1.5)) : std::nullopt;
                         }};
      const RenderParams p = controller.choose(req);
      const std::uint64_t id = next_frame++;
      const double a = synthetic_ms(p) * std::max(0.2, 1.0 + noise * e(rng));
      const double b = synthetic_ms(p, 1.5) * std::max(0.2, 1.0 + noise * e(rng));
      controller.observe(record("a", id, p, a));
      controller.observe(record("b", id, p, b));
      WallFrame f;
      f.frame_id = id;
      f.params = p;
      f.slowest_ms = std::max(a, b);
      f.records = 2;
      frames.push_back({f, budget});
    }
  }
  std::size_t switches_since(std::size_t first) const {
    std::size_t n = 0;
    for (std::size_t i = first + 1; i < frames.size(); ++i) {
      if (control_label(frames[i].frame.params, {}) != control_label(frames[i - 1].frame.params, {})) ++n;
    }
    return n;
  }
};

ControllerOptions two_nodes() {
  ControllerOptions o;
  o.nodes = 2;
  return o;
}

// Brute force over the grid (and ERT flipped when `ert_toggle`): least prior
// loss whose exact slowest time fits target x budget.
RenderParams best_feasible(const ControllerOptions& o, const RenderParams& base, double budget,
                           bool ert_toggle = false) {
  const QualityModel q(o.reference_sample_dist, ert_toggle ? 1 : 0);
  RenderParams best = base;
  double best_loss = std::numeric_limits<double>::infinity();
  for (int flip = 0; flip <= (ert_toggle ? 1 : 0); ++flip) {
    for (double s : o.sample_dists) {
      for (double f : o.image_factors) {
        RenderParams p = base;
        p.sample_dist = s;
        p.image_factor = f;
        p.ert = flip ? !base.ert : base.ert;
        const double loss = q.loss(q.features(s, f, ert_toggle ? std::vector<bool>{flip != 0} : std::vector<bool>{}));
        if (synthetic_ms(p, 1.5) <= o.target * budget && loss < best_loss) {
          best = p;
          best_loss = loss;
        }
      }
    }
  }
  return best;
}

}  // namespace

TEST_CASE("Voltune controller converges to the best feasible setting and stays", "[common.controller]") {
  const ControllerOptions o = two_nodes();
  VoltuneController c(o);
  Sim sim{c, RenderParams{}};
  sim.run(40, 120.0);
  const RenderParams want = best_feasible(o, sim.base, 120.0);
  const RenderParams& got = sim.frames.back().frame.params;
  CHECK(got.sample_dist == want.sample_dist);
  CHECK(got.image_factor == want.image_factor);
  CHECK(sim.frames.front().frame.params == sim.base);  // nothing predicted before the first frame
  CHECK(sim.switches_since(5) == 0);
  CHECK(synthetic_ms(got, 1.5) <= o.target * 120.0);
  CHECK(synthetic_ms(got, 1.5) >= 0.8 * 120.0);
}

TEST_CASE("Voltune controller does not oscillate under 20 percent noise", "[common.controller]") {
  ControllerOptions o = two_nodes();
  VoltuneController c(o);
  Sim sim{c, RenderParams{}, 0.2, 7};
  sim.run(200, 120.0);
  const std::size_t with_hysteresis = sim.switches_since(10);
  // Without hysteresis: switch at once to whatever is best this frame.
  ControllerOptions jumpy = o;
  jumpy.keep_low = jumpy.switch_up = jumpy.target = 0.95;
  jumpy.keep_high = 1.0;
  jumpy.switch_gain = 0.0;
  jumpy.confirm_frames = 1;
  VoltuneController j(jumpy);
  Sim sim2{j, RenderParams{}, 0.2, 7};
  sim2.run(200, 120.0);
  const std::size_t without = sim2.switches_since(10);
  INFO("switches with hysteresis " << with_hysteresis << ", without " << without);
  CHECK(with_hysteresis <= 8);
  CHECK(without >= 4 * std::max<std::size_t>(with_hysteresis, 1));
  // Still holding the budget: every setting's true time within the band.
  for (std::size_t i = 10; i < sim.frames.size(); ++i) {
    const double t = synthetic_ms(sim.frames[i].frame.params, 1.5);
    INFO("frame " << i << ": " << control_label(sim.frames[i].frame.params, {}) << " takes " << t);
    CHECK(t >= 0.7 * 120.0);
    CHECK(t <= 1.1 * 120.0);
  }
}

TEST_CASE("Voltune controller reacts to a budget change", "[common.controller]") {
  const ControllerOptions o = two_nodes();
  VoltuneController c(o);
  Sim sim{c, RenderParams{}};
  sim.run(30, 200.0);
  CHECK(sim.frames.back().frame.params == best_feasible(o, sim.base, 200.0));
  sim.run(6, 60.0);
  // Over the emergency level: the very next frame switches.
  CHECK(synthetic_ms(sim.frames[31].frame.params, 1.5) <= o.target * 60.0);
  CHECK(sim.frames.back().frame.params == best_feasible(o, sim.base, 60.0));
  sim.run(10, 400.0);  // more time: finer, after the confirmation frames
  CHECK(sim.frames.back().frame.params == best_feasible(o, sim.base, 400.0));
}

TEST_CASE("Voltune controller corrects a biased cost model", "[common.controller]") {
  ControllerOptions o = two_nodes();
  VoltuneController c(o);
  // The model predicts half the time it takes: after a few frames the
  // correction is 2 and the choice fits the true time.
  std::uint64_t id = 1;
  RenderParams p;
  for (int i = 0; i < 30; ++i) {
    p = c.choose({RenderParams{}, 120.0,
                  [](const RenderParams& q) { return std::optional<double>(0.5 * synthetic_ms(q, 1.5)); }});
    c.observe(record("a", id, p, synthetic_ms(p)));
    c.observe(record("b", id, p, synthetic_ms(p, 1.5)));
    ++id;
  }
  CHECK(c.correction() == Approx(2.0));
  CHECK(synthetic_ms(p, 1.5) <= 1.1 * 120.0);
  CHECK(synthetic_ms(p, 1.5) >= 0.8 * 120.0);
}

TEST_CASE("Voltune controller switches a toggle when it buys finer sampling", "[common.controller]") {
  ControllerOptions o = two_nodes();
  o.toggles = {"ert"};
  VoltuneController c(o);
  RenderParams base;
  base.ert = false;  // 1.8x slower without ERT in synthetic_ms
  Sim sim{c, base};
  sim.run(30, 40.0);
  const RenderParams& got = sim.frames.back().frame.params;
  // At 40 ms the toggle's prior loss (1e-3) is less than what the finer
  // sampling it buys saves: ERT goes on.
  CHECK(got.ert);
  CHECK(got == best_feasible(o, base, 40.0, true));
  CHECK(synthetic_ms(got, 1.5) <= o.target * 40.0);
  // With a generous budget the session's own state (ERT off) wins.
  sim.run(30, 400.0);
  CHECK_FALSE(sim.frames.back().frame.params.ert);
  CHECK(sim.frames.back().frame.params == best_feasible(o, base, 400.0, true));
}

TEST_CASE("Quality model learns the loss of each knob from MS-SSIM", "[common.controller]") {
  QualityModel q(0.5, 0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> s(0.5, 4.0), f(1.0, 4.0);
  // Truth: imageFactor costs 5x the prior, sampleDist the prior.
  for (int i = 0; i < 64; ++i) {
    const auto x = q.features(s(rng), f(rng), {});
    q.observe(x, 1.0 - (1.13e-4 * x[0] + 4.6e-3 * x[1]));
  }
  CHECK(q.coefficients()[0] == Approx(1.13e-4).epsilon(0.3));
  CHECK(q.coefficients()[1] == Approx(4.6e-3).epsilon(0.15));
}

TEST_CASE("Wall frames complete with every node and take the slowest time", "[common.controller]") {
  WallFrameTracker t(3);
  RenderParams p;
  t.add(record("a", 1, p, 10.0, 0.99));
  t.add(record("b", 1, p, 30.0, 0.97));
  CHECK_FALSE(t.newest_complete().has_value());
  t.add(record("c", 1, p, 20.0));
  t.add(record("a", 2, p, 50.0));
  const auto f = t.newest_complete();
  REQUIRE(f.has_value());
  CHECK(f->frame_id == 1);
  CHECK(f->slowest_ms == 30.0);
  REQUIRE(f->mssim.has_value());
  CHECK(*f->mssim == Approx(0.98));  // equal tiles: the mean of the two that measured
}

TEST_CASE("With a node down, frames complete with the nodes asked and the controller still moves",
          "[common.controller]") {
  WallFrameTracker t(3);
  RenderParams p;
  t.expect(1, 2);  // asked of the two live nodes
  t.add(record("a", 1, p, 10.0));
  CHECK_FALSE(t.newest_complete().has_value());
  t.add(record("b", 1, p, 30.0));
  REQUIRE(t.newest_complete().has_value());
  CHECK(t.newest_complete()->slowest_ms == 30.0);
  t.add(record("a", 2, p, 10.0));  // not expected: all three are needed
  t.add(record("b", 2, p, 10.0));
  CHECK(t.newest_complete()->frame_id == 1);

  // The VTK rule (it moves on measured wall frames only) on a two-node wall
  // whose node b is down: each frame asked of a alone still counts.
  VtkController c(two_nodes());
  RenderParams base;
  base.sample_dist = 0.5;
  std::size_t switches = 0;
  RenderParams last = base;
  for (std::uint64_t id = 1; id <= 30; ++id) {
    const RenderParams q = c.choose({base, 60.0, nullptr});
    if (control_label(q, {}) != control_label(last, {})) ++switches;
    last = q;
    c.expect(id, 1);
    c.observe(record("a", id, q, synthetic_ms(q)));
  }
  CHECK(switches >= 1);
  CHECK(last.sample_dist > base.sample_dist);
}

TEST_CASE("VTK rule reproduces ComputeReductionFactor step by step", "[common.controller]") {
  // allocated 100 ms; full = measured / RF; RF = mean(allocated / full, RF); snapped.
  CHECK(vtk_reduction_factor(1.0, 100.0, 400.0) == 0.5);   // new 0.25, mean 0.625
  CHECK(vtk_reduction_factor(0.5, 100.0, 210.0) == 0.2);   // new 0.238, mean 0.369
  CHECK(vtk_reduction_factor(0.2, 100.0, 90.0) == 0.2);    // new 0.222, mean 0.211
  CHECK(vtk_reduction_factor(0.2, 100.0, 30.0) == 0.2);    // new 0.667, mean 0.433: slow to come back
  CHECK(vtk_reduction_factor(0.5, 100.0, 20.0) == 1.0);    // new 2.5, mean 1.5, clamped to 1
  CHECK(vtk_reduction_factor(0.1, 100.0, 2000.0) == 0.1);  // below 0.2: 0.1, the floor (1/RF <= 10)

  ControllerOptions o;
  VtkController c(o);
  RenderParams base;
  base.sample_dist = 0.5;
  base.image_factor = 1.5;
  const auto ask = [&] { return c.choose({base, 100.0, {}}); };
  CHECK(ask() == base);  // RF 1 until a frame is measured
  c.observe(record("local", 1, base, 400.0));
  RenderParams p = ask();
  CHECK(c.reduction_factor() == 0.5);
  CHECK(p.sample_dist == 1.0);   // sample distance / RF
  CHECK(p.image_factor == 1.5);  // the image size stays
  CHECK(ask() == p);             // no new frame: no new step
  c.observe(record("local", 2, p, 210.0));
  p = ask();
  CHECK(c.reduction_factor() == 0.2);
  CHECK(p.sample_dist == Approx(2.5));
}

TEST_CASE("DFR rule reproduces Equalizer's zoom step by step", "[common.controller]") {
  CHECK(dfr_zoom(1.0, 50.0, 200.0) == Approx(0.75));  // (sqrt(1/4) - 1) / 2 + 1
  CHECK(dfr_zoom(0.75, 50.0, 112.5) == Approx(0.75 * (1.0 + (std::sqrt(50.0 / 112.5) - 1.0) * 0.5)));
  CHECK(dfr_zoom(0.5, 50.0, 12.5) == Approx(0.5 * 1.5));  // sqrt(4) = 2: faster grows the zoom
  CHECK(dfr_zoom(0.5, 50.0, 12.5, 1.0) == Approx(1.0));

  ControllerOptions o;
  o.max_image_factor = 3.0;
  DfrController c(o);
  RenderParams base;
  const auto ask = [&] { return c.choose({base, 50.0, {}}); };
  CHECK(ask() == base);
  c.observe(record("local", 1, base, 200.0));
  RenderParams p = ask();
  CHECK(p.image_factor == Approx(1.0 / 0.75));
  CHECK(p.sample_dist == base.sample_dist);
  c.observe(record("local", 2, p, 112.5));
  p = ask();
  CHECK(c.zoom() == Approx(0.75 * (1.0 + (std::sqrt(50.0 / 112.5) - 1.0) * 0.5)));
  for (std::uint64_t id = 3; id < 20; ++id) {
    c.observe(record("local", id, p, 1000.0));
    p = ask();
  }
  CHECK(p.image_factor == Approx(3.0));  // the ceiling
  for (std::uint64_t id = 20; id < 60; ++id) {
    c.observe(record("local", id, p, 1.0));
    p = ask();
  }
  CHECK(p.image_factor == Approx(1.0));  // never finer than the session's own
}

TEST_CASE("Control summary counts frames within 15 percent and switches", "[common.controller]") {
  std::vector<ControlledFrame> frames;
  RenderParams a, b;
  b.image_factor = 2.0;
  const double times[] = {100, 114, 86, 120, 50, 100};
  const RenderParams* params[] = {&a, &a, &b, &b, &a, &a};
  for (int i = 0; i < 6; ++i) {
    WallFrame f;
    f.frame_id = static_cast<std::uint64_t>(i + 1);
    f.params = *params[i];
    f.slowest_ms = times[i];
    if (i < 2) f.mssim = 0.99 + 0.005 * i;
    frames.push_back({f, 100.0});
  }
  const ControlSummary s = summarize_control(frames, {});
  CHECK(s.frames == 6);
  CHECK(s.within_15 == Approx(4.0 / 6.0));
  CHECK(s.over_15 == Approx(1.0 / 6.0));
  CHECK(s.under_15 == Approx(1.0 / 6.0));
  CHECK(s.switches == 2);
  REQUIRE(s.mean_mssim.has_value());
  CHECK(*s.mean_mssim == Approx(0.9925));
  CHECK(s.mssim_frames == 2);
}

TEST_CASE("Controller options are checked and name what is wrong", "[common.controller]") {
  ControllerOptions o;
  o.toggles = {"shadng"};
  auto s = validate(o);
  REQUIRE_FALSE(s);
  CHECK_THAT(s.error().message, Catch::Contains("'shadng' is not a toggle") && Catch::Contains("shading"));
  o.toggles = {"pregrad"};
  CHECK(validate(o));
  o.image_factors = {0.5};
  s = validate(o);
  REQUIRE_FALSE(s);
  CHECK_THAT(s.error().message, Catch::Contains("image_factors"));
  CHECK(parse_controller_kind("dfr") == ControllerKind::Dfr);
  CHECK_FALSE(parse_controller_kind("VTK").has_value());
}
