// Tiny and huge steps (docs/robustness.md): sampleDist 0.01 with ~10^5
// samples per ray stays bounded and converges to the fine-step integral;
// sampleDist larger than the volume takes one sample per ray over the whole
// chord. Compared with the oracle at the same step, the oracle at a ten times
// finer step, and the exact answer of a homogeneous medium,
// 1 - (1 - alpha)^(L / ref) whatever the step.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "tests/robust/robust_util.hpp"

using namespace voltune;
using namespace voltune::test;
using namespace voltune::robust;

namespace {

// A long constant medium, len x 2 x 2 voxels of value 128.
Volume long_bar(std::uint32_t len) {
  Volume vol;
  vol.dims = {len, 2, 2};
  vol.value_min = 0.0;
  vol.value_max = 255.0;
  vol.voxels.assign(vol.voxel_count(), std::byte{128});
  vol.description = "constant " + std::to_string(len) + "x2x2";
  return vol;
}

}  // namespace

TEST_CASE("Tiny steps: 5 * 10^4 samples per ray stay bounded and match the exact homogeneous integral", "[robust]") {
  // A 512 x 2 x 2 constant medium seen from inside one end along its axis
  // with a narrow field of view: every ray runs ~511.7 voxels, 51170 samples
  // at sampleDist 0.01. alpha 0.004 per voxel: A = 1 - 0.996^511.7 = 0.871,
  // neither end saturated, so a drift either way shows. Rendered on black
  // with white emission and on white (A and 1 - A seen from both sides).
  const Volume vol = long_bar(512);
  const double alpha = 0.004;
  const glm::dvec3 rgb{1.0, 0.6, 0.2};
  const TransferFunction tf = constant_tf(rgb, alpha);
  const Box box = centred_box(vol.extent());
  const glm::dvec3 eye{box.min.x + 0.3, 0.0, 0.0};
  const Camera cam = look_at(eye, eye + glm::dvec3{1, 0, 0}, {0, 0, 1}, 0.2);
  const auto view = whole_image(8, 8);
  for (double dist : {0.01, 0.5}) {
    for (const glm::dvec3 bg : {glm::dvec3{0.0}, glm::dvec3{1.0}}) {
      RenderParams p = plain(false);
      p.sample_dist = dist;
      p.background = bg;
      const FrameResult r = render_or_fail(caster_with(vol, tf), cam, view, p);
      const Homogeneous h = against_exact(vol, r.image, cam, view, p, rgb, alpha);
      INFO("sampleDist " << dist << ", background " << bg.x << ": max deviation " << h.max_dev
                         << " levels from the exact answer, A " << h.min_opacity << " .. " << h.max_opacity
                         << ", samples " << r.counters->samples << " (exact " << h.samples << ", " << h.ambiguous
                         << " rays near a step boundary)");
      if (report_enabled()) {
        std::printf("homogeneous 511.7 voxels, sampleDist %.3g, bg %.0f: dev %.4f, A %.4f, samples %llu / %llu\n",
                    dist, bg.x, h.max_dev, h.max_opacity, static_cast<unsigned long long>(r.counters->samples),
                    static_cast<unsigned long long>(h.samples));
      }
      CHECK(h.entered == 64);
      CHECK(r.counters->rays == 64);
      CHECK(h.min_opacity > 0.8);
      CHECK(h.max_opacity < 0.9);
      CHECK(h.max_dev <= kRounding + kFloat32);
      // One sample per segment: ceil(L / step) per ray.
      const auto diff = r.counters->samples > h.samples ? r.counters->samples - h.samples
                                                        : h.samples - r.counters->samples;
      CHECK(diff <= h.ambiguous);
      if (dist == 0.01) CHECK(r.counters->samples > 64u * 51'000u);
    }
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Tiny steps: 10^5 samples per ray render exactly or fail loudly, never truncated", "[robust]") {
  // llvmpipe (lavapipe) guards against endless loops by ending every loop of
  // a shader after 65535 iterations in all: a ray of 10^5 segments would be
  // cut at ~65531 samples and the image would silently show 64 % of the
  // chord (measured before the fix: 28 levels off, samples 65531 per ray).
  // The shader now flags a loop that ended with segments left and no ERT,
  // and the frame is refused with a message; devices without such a limit
  // render it and must match the exact answer.
  const Volume vol = long_bar(1024);
  const double alpha = 0.002;
  const glm::dvec3 rgb{1.0, 0.6, 0.2};
  const TransferFunction tf = constant_tf(rgb, alpha);
  const Box box = centred_box(vol.extent());
  const glm::dvec3 eye{box.min.x + 0.3, 0.0, 0.0};
  const Camera cam = look_at(eye, eye + glm::dvec3{1, 0, 0}, {0, 0, 1}, 0.1);
  const auto view = whole_image(8, 8);
  RenderParams p = plain(false);
  p.sample_dist = 0.01;
  RayCaster& caster = caster_with(vol, tf);
  auto r = caster.render(cam, view, p);
  if (gpu().device.info().kind == vk::DeviceKind::Cpu) {
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains("cut 64 rays short") && Catch::Contains("65535"));
    // The same caster renders the next, shorter frame.
    p.sample_dist = 0.02;
    auto ok = caster.render(cam, view, p);
    REQUIRE(ok.ok());
    const Homogeneous h = against_exact(vol, ok->image, cam, view, p, rgb, alpha);
    CHECK(h.max_dev <= kRounding + kFloat32);
  } else {
    REQUIRE(r.ok());
    const Homogeneous h = against_exact(vol, r->image, cam, view, p, rgb, alpha);
    INFO("max deviation " << h.max_dev);
    CHECK(h.max_dev <= kRounding + kFloat32);
    CHECK(r->counters->samples > 64u * 102'000u);
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Tiny steps on a varying field: the oracle at the same step, converging to a finer one", "[robust]") {
  // sphere:16 at sampleDist 0.01 (up to ~2700 samples per ray), shaded:
  // against the oracle at the same step at the usual tolerances, and the
  // oracle's own convergence to sampleDist 0.001. The midpoint rule's error
  // on this piecewise-smooth integrand (trilinear and TF kinks) is second
  // order per kink: between 0.01 and 0.001 below 0.05 level (measured
  // 0.0001), so the GPU at 0.01 is within rounding + float32 + 0.05 of the
  // fine-step integral.
  const Volume vol = load_or_fail("sphere:16");
  const TransferFunction grey = preset_or_fail("grey");
  const Camera cam = orbit(vol, 30, 20);
  const auto view = whole_image(16, 16);
  RenderParams p = plain(true);
  p.sample_dist = 0.01;
  compare_all(vol, grey, cam, view, p, "sphere:16 sampleDist 0.01");
  const auto view12 = whole_image(12, 12);
  RenderParams fine = p;
  fine.sample_dist = 0.001;
  const oracle::OracleImage a = oracle::render_oracle(vol, grey, cam, view12, p);
  const oracle::OracleImage b = oracle::render_oracle(vol, grey, cam, view12, fine);
  double convergence = 0.0, opacity = 0.0;
  for (std::size_t i = 0; i < a.colour.size(); ++i) {
    for (int c = 0; c < 3; ++c) convergence = std::max(convergence, 255.0 * std::abs(a.colour[i][c] - b.colour[i][c]));
    opacity = std::max(opacity, a.opacity[i]);
    CHECK(a.opacity[i] >= 0.0);
    CHECK(a.opacity[i] <= 1.0);
  }
  CHECK(b.stats.samples > 9 * a.stats.samples);
  INFO("oracle sampleDist 0.01 vs 0.001: " << convergence << " levels; opacity up to " << opacity);
  if (report_enabled()) std::printf("convergence 0.01 -> 0.001: %.5f levels\n", convergence);
  CHECK(opacity > 0.5);
  CHECK(convergence <= 0.05);
  const FrameResult g = render_or_fail(caster_with(float_copy(vol), grey), cam, view12, p);
  const Agreement fine_agreement = agreement(g.image, b);
  INFO("GPU at 0.01 against the oracle at 0.001: deviation " << fine_agreement.max_dev);
  if (exact_float_filter()) CHECK(fine_agreement.max_dev <= kRounding + kFloat32 + 0.05);
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Huge steps: sampleDist larger than the volume takes one sample over the whole chord", "[robust]") {
  // n = max(1, ceil(L / step)) = 1: the one segment is the whole chord,
  // sampled at its midpoint and composited with its full length, so no part
  // of the volume is skipped: a homogeneous medium gives exactly
  // 1 - (1 - alpha)^(L / ref) at any step.
  SECTION("a constant medium: the exact answer") {
    const Volume vol = constant_volume(16, 128);
    const glm::dvec3 rgb{0.3, 1.0, 0.5};
    const double alpha = 0.12;
    const TransferFunction tf = constant_tf(rgb, alpha);
    const Camera cam = orbit(vol, 30, 20, 1.2);
    const auto view = whole_image(48, 48);
    for (double dist : {28.0, 1000.0}) {  // the diagonal is 27.7 voxels
      RenderParams p = plain(false);
      p.sample_dist = dist;
      const FrameResult r = render_or_fail(caster_with(vol, tf), cam, view, p);
      const Homogeneous h = against_exact(vol, r.image, cam, view, p, rgb, alpha);
      INFO("sampleDist " << dist << ": deviation " << h.max_dev << ", A up to " << h.max_opacity);
      CHECK(h.max_dev <= kRounding + kFloat32);
      CHECK(h.max_opacity > 0.9);
      CHECK(r.counters->rays == h.entered);
      CHECK(r.counters->samples == r.counters->rays);
    }
  }
  SECTION("the sphere against the oracle, and with ERT and ESS on") {
    const Volume vol = load_or_fail("sphere:32");
    const TransferFunction grey = preset_or_fail("grey");
    const Camera cam = orbit(vol, 30, 20);
    const auto view = whole_image(64, 64);
    for (double dist : {100.0, 1000.0}) {
      RenderParams p = plain(true);
      p.sample_dist = dist;
      // One sample per ray: the UNORM8 filter's error (<= 0.55 value level)
      // is not averaged along the ray but reaches the pixel through the
      // whole chord's opacity, 1 - (1 - v / 2)^L, steep in v: measured 5
      // levels, 55.5 dB.
      compare_all(vol, grey, cam, view, p, "sphere sampleDist " + std::to_string(int(dist)),
                  Unorm8Tolerance{8, 52.0, 0.9995});
      // One segment: ERT has nothing left to stop, ESS nothing to skip.
      RenderParams all;  // the occupancy grid on too: it never changes an image
      all.sample_dist = dist;
      all.gradients = GradientSource::Central;
      const FrameResult a = render_or_fail(caster_with(vol, grey), cam, view, p);
      const FrameResult b = render_or_fail(caster_with(vol, grey), cam, view, all);
      CHECK(a.image == b.image);
      CHECK(a.counters->samples == a.counters->rays);
      CHECK(b.counters->samples == b.counters->rays);
      CHECK(b.counters->ert_rays == 0);
    }
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}
