// Pre-integrated transfer functions (RenderParams::preintegrated,
// docs/raycaster.md) against the float64 oracle: the GPU replays its table
// exactly (same table, same segments), the table stays within a measured
// bound of the exact integral (fine sub-steps over the control points), and
// at steps larger than a voxel pre-integration is closer to the fine-step
// image than one sample per segment: thin features, steep ramps, big steps.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>
#include <cstdio>

#include "common/preintegration.hpp"
#include "tests/robust/robust_util.hpp"

using namespace voltune;
using namespace voltune::test;
using namespace voltune::robust;

namespace {

// Opaque only in [centre - width, centre + width] (alpha 1 at the centre).
TransferFunction thin_band(double centre, double width) {
  return {"band",
          {{0.0, {0, 0, 0, 0}},
           {centre - width, {0.2, 0.6, 1.0, 0.0}},
           {centre, {1.0, 0.9, 0.4, 1.0}},
           {centre + width, {1.0, 0.3, 0.1, 0.0}},
           {1.0, {0, 0, 0, 0}}}};
}

// Transparent below `at`, a ramp to alpha 0.6 over `width`, then flat.
TransferFunction steep_ramp(double at, double width) {
  return {"ramp",
          {{0.0, {0, 0, 0, 0}}, {at, {0.1, 0.2, 0.9, 0.0}}, {at + width, {1.0, 0.7, 0.2, 0.6}}, {1.0, {1.0, 0.9, 0.8, 0.6}}}};
}

RenderParams preint(double sample_dist) {
  RenderParams p = plain(true);
  p.preintegrated = true;
  p.sample_dist = sample_dist;
  return p;
}

// The exact integral of a segment, split at the TF's control points so no
// sub-step's middle sits on one: where alpha is 1 the capped extinction
// would make that sub-step a wall (3e-3 of error in this reference).
glm::dvec4 exact_segment(const TransferFunction& tf, double front, double back, double length) {
  const auto at = [&](double v) { return tf.evaluate(v); };
  if (front == back) return preintegrate_segment(at, front, back, length, 1);
  std::vector<double> cuts{front};
  for (const TfPoint& p : tf.points) {
    if (p.value > std::min(front, back) && p.value < std::max(front, back)) cuts.push_back(p.value);
  }
  std::sort(cuts.begin() + 1, cuts.end(), [&](double x, double y) { return (x < y) == (front < back); });
  cuts.push_back(back);
  glm::dvec3 colour(0.0);
  double opacity = 0.0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double part = std::abs(cuts[i + 1] - cuts[i]);
    const glm::dvec4 s = preintegrate_segment(at, cuts[i], cuts[i + 1], length * part / std::abs(back - front),
                                              64 + static_cast<std::uint32_t>(part * 65536));
    colour += (1.0 - opacity) * s.a * glm::dvec3(s);
    opacity += (1.0 - opacity) * s.a;
  }
  return {opacity > 0.0 ? colour / opacity : colour, opacity};
}

}  // namespace

TEST_CASE("preintegrate_segment: constant values give the per-sample formula, zero length nothing", "[robust]") {
  const auto tf = [](double) { return glm::dvec4(0.2, 0.4, 0.6, 0.3); };
  for (const double len : {0.1, 0.5, 1.0, 3.0}) {
    const glm::dvec4 s = preintegrate_segment(tf, 0.4, 0.4, len, 64);
    CHECK(s.a == Approx(1.0 - std::pow(0.7, len)).epsilon(1e-12));
    CHECK(s.r == Approx(0.2).epsilon(1e-12));
  }
  CHECK(preintegrate_segment(tf, 0.1, 0.9, 0.0, 16).a == 0.0);
  // Order matters for colour (front to back), not for opacity.
  const auto ramp = [](double v) { return glm::dvec4(v, 0.0, 1.0 - v, 0.5); };
  const glm::dvec4 up = preintegrate_segment(ramp, 0.0, 1.0, 2.0, 4096);
  const glm::dvec4 down = preintegrate_segment(ramp, 1.0, 0.0, 2.0, 4096);
  CHECK(up.a == Approx(down.a).epsilon(1e-12));
  CHECK(up.r < 0.5);   // the front (low values, blue) dominates
  CHECK(down.r > 0.5);
}

TEST_CASE("The pre-integration table: entries against the exact integral, emptiness kept", "[robust]") {
  // Emptiness: alpha > 0 exactly where the TF is visible somewhere in [front, back].
  const auto visible = [](const TransferFunction& tf, double lo, double hi) {
    for (int k = 0; k <= 20000; ++k) {
      if (tf.evaluate(lo + (hi - lo) * k / 20000.0).a > 0.0) return true;
    }
    return false;
  };
  struct Case { TransferFunction tf; double len, bound; };
  // Measured worst |alpha - exact|: the band that touches alpha 1 (a log
  // singularity of the extinction) 2.2e-5 / 2.4e-5, the ramp 1.5e-7 / 2.4e-7
  // (float32 rounding); the table of sub-steps per entry before it 4.6e-3 /
  // 1.1e-2 and 2.7e-4 / 6.2e-4.
  for (const Case& c : {Case{thin_band(0.5, 0.01), 0.5, 1e-4}, Case{thin_band(0.5, 0.01), 2.0, 1e-4},
                        Case{steep_ramp(0.4, 0.005), 0.5, 1e-6}, Case{steep_ramp(0.4, 0.005), 2.0, 1e-6}}) {
    const TransferFunction& tf = c.tf;
    const double len = c.len;
    const PreintegrationTable t = build_preintegration_table(tf, len, 256, 2);
    REQUIRE(t.texels.size() == 256u * 256u);
    double worst = 0.0;
    std::size_t empty_mismatch = 0;
    for (std::uint32_t j = 0; j < 256; j += 5) {
      for (std::uint32_t i = 0; i < 256; i += 3) {
        const double f = i / 255.0, b = j / 255.0;
        const glm::dvec4 exact = exact_segment(tf, f, b, len);
        const glm::vec4 e = t.texels[std::size_t{j} * 256 + i];
        worst = std::max(worst, std::abs(static_cast<double>(e.a) - exact.a));
        if ((e.a > 0.0f) != visible(tf, std::min(f, b), std::max(f, b))) ++empty_mismatch;
      }
    }
    std::printf("pre-integration table, %s, length %.1f: max |alpha - exact| %.2e, built in %.0f ms\n",
                tf.name.c_str(), len, worst, t.build_ms);
    CHECK(worst < c.bound);
    CHECK(empty_mismatch == 0);
  }
}

TEST_CASE("Pre-integrated GPU images replay the oracle's table: thin bands, steep ramps, big steps", "[robust]") {
  const Volume vol = float_copy(load_or_fail("sphere:40"));
  const Camera cam = orbit(vol, 30, 20);
  const auto view = whole_image(48, 40);
  const TransferFunction tfs[] = {thin_band(0.5, 0.01), steep_ramp(0.4, 0.005), preset_or_fail("grey")};
  for (const auto& tf : tfs) {
    for (const double sd : {0.5, 1.0, 2.5, 4.0}) {
      const Run r = run(vol, tf, cam, view, preint(sd), true, tf.name + " sampleDist " + std::to_string(sd));
      check_float_path(r, 0.0, "sphere");
      check_counters(r);
      CHECK(r.gpu.variant.variant.preintegrated);
    }
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Pre-integration at big steps is closer to the fine-step image than one sample per segment", "[robust]") {
  // The fine-step truth: the oracle's plain integral (exact TF) at sampleDist 0.05.
  const Volume vol = float_copy(load_or_fail("sphere:40"));
  const Camera cam = orbit(vol, 30, 20);
  const auto view = whole_image(48, 40);
  for (const auto& tf : {thin_band(0.5, 0.01), steep_ramp(0.4, 0.005)}) {
    RenderParams fine = plain(true);
    fine.sample_dist = 0.05;
    const ImageRGBA8 truth = oracle::to_rgba8(oracle::render_oracle(vol, tf, cam, view, fine, {}));
    for (const double sd : {1.0, 2.0, 4.0}) {
      RenderParams once = plain(true);
      once.sample_dist = sd;
      const FrameResult a = render_or_fail(caster_with(vol, tf), cam, view, once);
      const FrameResult b = render_or_fail(caster_with(vol, tf), cam, view, preint(sd));
      const ImageDiff da = compare(a.image, truth), db = compare(b.image, truth);
      std::printf("%s sampleDist %.1f against the fine-step image: one sample %.1f dB (max %d), pre-integrated %.1f dB (max %d)\n",
                  tf.name.c_str(), sd, da.psnr, da.max_abs, db.psnr, db.max_abs);
      INFO(tf.name << " sampleDist " << sd << ": one sample " << da.psnr << " dB, pre-integrated " << db.psnr << " dB");
      CHECK(db.psnr > da.psnr + 3.0);
    }
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Pre-integrated with ERT, ESS and backtracking replays the oracle's decisions", "[robust]") {
  const Volume vol = float_copy(load_or_fail("sphere:40"));
  const Camera cam = orbit(vol, 30, 20);
  const auto view = whole_image(48, 40);
  for (const double sd : {0.5, 2.0}) {
    RenderParams p = preint(sd);
    p.ert = p.ess = p.adaptive = true;
    p.ess_factor = 6;
    const Run r = run(vol, thin_band(0.5, 0.01), cam, view, p, true, "band ERT+ESS sampleDist " + std::to_string(sd),
                      oracle::Optimisations::of(p));
    check_float_path(r, 0.0, "sphere");
    check_counters(r);
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Pre-integrated: the occupancy grid skips only segments the table makes empty", "[robust]") {
  // Bricks empty under the TF hold only transparent values, so a segment
  // inside them is empty in the table; the table's bilinear filter can give
  // a neighbour's tiny alpha at the edge of an empty range (measured below).
  const Volume vol = load_or_fail("ml:64");
  RayCaster& caster = caster_with(vol, preset_or_fail("ml"));
  const Camera cam = orbit(vol, 30, 20);
  RenderParams a = preint(0.5);
  a.ess_grid = false;
  RenderParams b = a;
  b.ess_grid = true;
  const FrameResult fa = render_or_fail(caster, cam, whole_image(96, 80), a);
  const FrameResult fb = render_or_fail(caster, cam, whole_image(96, 80), b);
  const ImageDiff d = compare(fa.image, fb.image);
  std::printf("pre-integrated ml:64 with and without the grid: max %d levels, %zu pixels differ, samples %llu -> %llu\n",
              d.max_abs, d.differing_pixels, static_cast<unsigned long long>(fa.counters->samples),
              static_cast<unsigned long long>(fb.counters->samples));
  CHECK(d.max_abs <= 1);
  CHECK(fb.counters->samples < fa.counters->samples);
  REQUIRE_NO_VALIDATION_MESSAGES();
}
