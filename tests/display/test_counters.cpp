#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

#include "common/camera.hpp"
#include "common/volume_io.hpp"
#include "tests/display/gpu_fixture.hpp"

using namespace voltune;
using namespace voltune::test;

namespace {

Volume constant_cube(std::uint32_t n) {
  std::vector<std::uint8_t> voxels(std::size_t{n} * n * n, 100);
  return *volume_from_source(voxels.data(), SourceType::UInt8, {n, n, n}, {1, 1, 1}, "constant");
}

TransferFunction constant_tf(double alpha) {
  return {"constant", {{0.0, {1, 1, 1, alpha}}, {1.0, {1, 1, 1, alpha}}}};
}

// Chord of a ray through the box, in float64 (0 when it misses).
double chord(const Ray& ray, const Box& box) {
  double t0 = -1e300, t1 = 1e300;
  for (int a = 0; a < 3; ++a) {
    if (ray.direction[a] == 0.0) {
      if (ray.origin[a] < box.min[a] || ray.origin[a] > box.max[a]) return 0.0;
      continue;
    }
    const double ta = (box.min[a] - ray.origin[a]) / ray.direction[a];
    const double tb = (box.max[a] - ray.origin[a]) / ray.direction[a];
    t0 = std::max(t0, std::min(ta, tb));
    t1 = std::min(t1, std::max(ta, tb));
  }
  t0 = std::max(t0, 0.0);
  return std::max(t1 - t0, 0.0);
}

struct Expected {
  std::uint64_t rays = 0, samples = 0, ert = 0, td = 0;
  std::uint64_t ambiguous = 0;  // rays whose count float32 may round differently
};

// Every ray of a constant medium of opacity alpha with ERT at 0.99 takes
// min(n, k_stop) samples, n = ceil(L / step), k_stop the first sample count
// with 1 - (1 - alpha)^(k step) >= 0.99; ERT fires when n > k_stop.
Expected expected_counts(const Camera& cam, const Box& box, std::uint32_t w, std::uint32_t h, double step,
                         std::uint64_t k_stop, std::uint32_t subgroup) {
  Expected e;
  std::vector<std::uint64_t> iterations(std::size_t{w} * h, 0);
  for (std::uint32_t y = 0; y < h; ++y) {
    for (std::uint32_t x = 0; x < w; ++x) {
      const double len = chord(wall_ray(cam, w, h, x + 0.5, y + 0.5), box);
      const double q = len / step;
      if (len > 0.0 && (len < 1e-4 || std::abs(q - std::round(q)) < 1e-3)) ++e.ambiguous;
      if (len <= 0.0) continue;
      const auto n = static_cast<std::uint64_t>(std::max(1.0, std::ceil(q)));
      ++e.rays;
      const std::uint64_t s = std::min(n, k_stop);
      e.samples += s;
      if (n > k_stop) ++e.ert;
      iterations[std::size_t{y} * w + x] = s;
    }
  }
  // Subgroups of 8 invocations cover 4 x 2 pixel blocks (RenderOptions::footprint);
  // w and h are multiples of the 8 x 8 workgroup here.
  (void)subgroup;
  for (std::uint32_t y0 = 0; y0 < h; y0 += 2) {
    for (std::uint32_t x0 = 0; x0 < w; x0 += 4) {
      std::uint64_t mx = 0;
      for (std::uint32_t y = y0; y < y0 + 2; ++y)
        for (std::uint32_t x = x0; x < x0 + 4; ++x) mx = std::max(mx, iterations[std::size_t{y} * w + x]);
      for (std::uint32_t y = y0; y < y0 + 2; ++y)
        for (std::uint32_t x = x0; x < x0 + 4; ++x) e.td += mx - iterations[std::size_t{y} * w + x];
    }
  }
  return e;
}

}  // namespace

TEST_CASE("Counters match a constant-opacity cube counted by hand", "[display.counters]") {
  const Volume vol = constant_cube(16);
  const double alpha = 0.5;
  RayCaster& caster = caster_with(vol, constant_tf(alpha));
  RenderParams p;
  p.sample_dist = 0.3;  // 16 / 0.3 = 53.3 steps head-on: no count sits on an integer
  const Box box = centred_box(vol.extent());
  const Camera cam = orbit_camera(box, 0, 0, 1.5);
  const std::uint32_t w = 64, h = 48;
  // 1 - 0.5^(0.3 k) >= 0.99 first at k = 23 (0.99167; k = 22 gives 0.98970).
  const std::uint64_t k_stop = 23;
  const std::uint32_t subgroup = gpu().device.info().subgroup_size;
  const FrameResult r = render_or_fail(caster, cam, whole_image(w, h), p);
  REQUIRE(r.counters.has_value());
  const GpuCounters& c = *r.counters;
  const Expected e = expected_counts(cam, box, w, h, 0.3, k_stop, subgroup);
  INFO("ambiguous rays " << e.ambiguous << ", rays " << c.rays << " vs " << e.rays << ", samples " << c.samples
                         << " vs " << e.samples << ", ert " << c.ert_rays << " vs " << e.ert << ", td " << c.td
                         << " vs " << e.td);
  CHECK(r.variant.variant.name() == "shading+pregrad+ert+opacityTable+counters");  // nothing to skip in a constant medium
  CHECK(e.ert > 100);
  CHECK(e.rays < std::uint64_t{w} * h);  // the cube does not fill the view
  CHECK(std::llabs(static_cast<long long>(c.rays - e.rays)) <= static_cast<long long>(e.ambiguous));
  CHECK(std::llabs(static_cast<long long>(c.samples - e.samples)) <= static_cast<long long>(e.ambiguous));
  CHECK(std::llabs(static_cast<long long>(c.ert_rays - e.ert)) <= static_cast<long long>(e.ambiguous));
  CHECK(c.non_empty == c.samples);  // every sample of the medium is non-empty
  CHECK(c.iterations == c.samples);  // no skipping, no backtracking
  if (subgroup == 8 && e.ambiguous == 0) CHECK(c.td == e.td);  // lavapipe's lanes: 4 x 2 pixels
  CHECK(c.td > 0);  // the silhouette mixes empty and full rays in one subgroup
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("td is zero when every lane takes the same number of steps", "[display.counters]") {
  // Camera inside an opaque cube: every ray enters and stops at its first sample.
  const Volume vol = constant_cube(16);
  RayCaster& caster = caster_with(vol, constant_tf(1.0));
  const Camera cam = orbit_camera(centred_box(vol.extent()), 30, 20, 0.01);
  const std::uint32_t w = 37, h = 29;  // not a multiple of the workgroup: edge lanes are idle
  const FrameResult r = render_or_fail(caster, cam, whole_image(w, h), {});
  const GpuCounters& c = *r.counters;
  const std::uint64_t pixels = std::uint64_t{w} * h;
  CHECK(c.rays == pixels);
  CHECK(c.samples == pixels);
  CHECK(c.non_empty == pixels);
  CHECK(c.ert_rays == pixels);
  CHECK(c.iterations == pixels);
  CHECK(c.td == 0);
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("A transparent view counts rays and samples but nothing non-empty", "[display.counters]") {
  const Volume vol = constant_cube(8);
  RayCaster& caster = caster_with(vol, constant_tf(0.0));
  RenderParams p;
  p.ess = false;
  p.ess_grid = false;
  const FrameResult r = render_or_fail(caster, orbit_camera(centred_box(vol.extent()), 0, 0, 0.01),
                                       whole_image(16, 16), p);
  CHECK(r.counters->rays == 256);
  CHECK(r.counters->samples >= 256);
  CHECK(r.counters->non_empty == 0);
  CHECK(r.counters->ert_rays == 0);
  SECTION("the occupancy grid leaps out of it after the first sample of each ray") {
    p.ess_grid = true;
    const FrameResult g = render_or_fail(caster, orbit_camera(centred_box(vol.extent()), 0, 0, 0.01),
                                         whole_image(16, 16), p);
    CHECK(g.counters->rays == 256);
    CHECK(g.counters->samples == 256);  // no brick is visible: one sample, then past the volume
    CHECK(g.counters->iterations == 256);
    CHECK(g.image == r.image);
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("GPU times are positive, ordered and on the node's clock", "[display.counters]") {
  const Volume vol = load_or_fail("ml:32");
  RayCaster& caster = caster_with(vol, preset_or_fail("ml"));
  const Camera cam = orbit_camera(centred_box(vol.extent()), 30, 20);
  const FrameResult a = render_or_fail(caster, cam, whole_image(96, 96), {});
  const FrameResult b = render_or_fail(caster, cam, whole_image(96, 96), {});
  REQUIRE(a.timings.time_ms.has_value());
  CHECK(*a.timings.time_ms > 0.0);
  CHECK(*a.timings.time_ms < a.timings.frame_ms);
  CHECK(a.timings.start_ns < a.timings.end_ns);
  CHECK(a.timings.end_ns <= b.timings.start_ns);
  CHECK(a.timings.breakdown.gpu_ms <= a.timings.frame_ms);
  if (gpu().device.info().calibrated_monotonic) {
    REQUIRE(a.timings.gpu_start_ns.has_value());
    CHECK(*a.timings.gpu_start_ns < *a.timings.gpu_end_ns);
    CHECK(*a.timings.gpu_end_ns < *b.timings.gpu_start_ns);
    // On the host clock within the frame, give or take 1 ms of calibration error.
    CHECK(*a.timings.gpu_start_ns > a.timings.start_ns - 1'000'000);
    CHECK(*a.timings.gpu_end_ns < a.timings.end_ns + 1'000'000);
  }
  if (gpu().device.info().kind == vk::DeviceKind::Cpu) {
    CHECK(a.util.source == "cpu");  // lavapipe: process CPU time over the frame
  }
  if (a.util.source != "none") {
    REQUIRE(a.util.util.has_value());
    CHECK(*a.util.util >= 0.0);
    CHECK(*a.util.util <= 100.0);
  } else {
    CHECK_FALSE(a.util.util.has_value());  // never an invented number
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}
