// The GPU ray caster against the float64 oracle (tests/oracle, docs/oracle.md).
//
// Where the two may differ, and by how much (in 8-bit levels of the output):
//  - 8-bit output rounding: the GPU rounds its float32 colour, the oracle's
//    colour is compared unrounded, so a perfect GPU is within 0.5 level.
//  - float32 arithmetic: sample positions t ~ 100-200 voxels from the eye
//    carry ~1e-5 voxel of error, the composite of <= 200 samples a relative
//    ~200 eps = 1.2e-5, the specular term (32 ks |n.l|^31 <= 11 times the
//    normal's error) stays < 1e-3: all together < 0.01 level; allowed 0.05.
//  - the TF table: exact at its entries, linear between them, so it differs
//    from the piecewise-linear TF only within one entry of a control point, by
//    at most |slope change| / (4 * 1023) (table_error() computes it). A ray
//    meets that at roughly one sample per control-point crossing; allowed: the
//    equivalent of two fully weighted samples, 2 * 255 * table_error.
//  - the volume filter: lavapipe filters float32 texels in float32 but returns
//    8-bit results for UNORM8 texels (measured in "lavapipe's UNORM8 filter"
//    below: the filtered value is rounded to an 8-bit level, 0.5 level, plus
//    8-bit weights, 2^-9 of the texel difference: <= 0.51 level on that
//    probe's 4-level steps, asserted <= 0.55; measured 0.507). Through the TF's steepest slope S that is up to
//    255 * S * 0.55 / 255 levels per sample (ml: ~3, jet: ~1.7, grey: ~0.6),
//    with a sign that changes from sample to sample (it depends on the
//    sample's fractional position) so it partly cancels along a ray. No tight
//    a-priori bound exists; the UNORM8 tolerances below are the measured
//    values with a margin of about 50 %.
// So every case is rendered twice: with the volume as float32 texels (the
// same normalised values) against tight, derived bounds that catch logic
// errors of a fraction of a level, and as the original UNORM8 volume against
// the measured filter-precision tolerances.
//
// The tight float32 bounds assume a device that filters float textures
// exactly in float32 (lavapipe, where CI runs). Hardware texture units
// quantise filter weights to subTexelPrecisionBits (8 on current GPUs); on
// those the float32 cases use the UNORM8 tolerances and say so.
//
// Set VOLTUNE_ORACLE_REPORT=1 to print every measured figure.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <sstream>
#include <string>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

#include "common/camera.hpp"
#include "common/image_quality.hpp"
#include "common/volume_io.hpp"
#include "tests/display/gpu_fixture.hpp"
#include "tests/oracle/oracle.hpp"
#include "tests/robust/robust_util.hpp"

using namespace voltune;
using namespace voltune::test;
using namespace voltune::robust;

// Helpers and tolerance constants: tests/robust/robust_util.hpp. The UNORM8
// tolerances there (unorm8_tolerance, kUnorm8Inside) are the measured values
// below with a margin of about 50 %:
//  - orbit 30,20, 96x96 (unshaded / shaded): ml:32 5 / 4 levels, 55.4 / 54.9
//    dB, MS-SSIM 0.99997 / 0.99994; sphere:32 1 / 3, 66.2 / 62.2 dB; jet 1 / 4,
//    67.1 / 63.0 dB; jet with spacing (0.5, 1, 1.5) 6, 61.3 dB; axis-aligned
//    and grazing sphere views <= 3, >= 60.6 dB.
//  - camera inside: a voxel covers many pixels, so the filter's 8-bit steps
//    show as coherent bands instead of averaging out over a ray, and the
//    shading normals from 8-bit central differences are coarse where the
//    gradient is small (the sphere's centre). Measured (unshaded / shaded):
//    ml 4 / 5 levels, >= 51.3 / 47.0 dB, MS-SSIM >= 0.9985 / 0.9965; sphere
//    1 / 9, >= 58.7 / 38.6 dB, >= 0.9996 / 0.9811.

// ---- The oracle on its own --------------------------------------------------

TEST_CASE("Oracle: a homogeneous medium composites to 1 - (1 - a)^(L / ref) whatever the step", "[robust]") {
  // Constant field 128/255 under the grey TF (rgba = v, v, v, v/2), unshaded.
  const Volume vol = constant_volume(16, 128);
  const TransferFunction tf = preset_or_fail("grey");
  const double v = 128.0 / 255.0;
  const Camera cam = orbit(vol, 30, 20);
  for (double dist : {0.5, 0.37, 1.0, 3.0, 1000.0}) {
    RenderParams p = plain(false);
    p.sample_dist = dist;
    for (std::uint32_t k : {40u, 47u, 52u}) {
      const oracle::OracleRay r = oracle::trace_ray(vol, tf, cam, whole_image(96, 96), p, k, k + 3);
      REQUIRE(r.entered);
      const double length = r.t1 - r.t0;
      const double expected = 1.0 - std::pow(1.0 - 0.5 * v, length / vol.min_spacing());
      INFO("sample_dist " << dist << " ray " << k << ": L " << length << ", " << r.segments << " segments");
      CHECK(r.acc.opacity == Approx(expected).margin(1e-12));
      CHECK(r.acc.colour.r == Approx(v * expected).margin(1e-12));
      CHECK(r.segments == static_cast<std::uint32_t>(std::max(1.0, std::ceil(length / dist))));
    }
  }
}

TEST_CASE("Oracle: the steps on their own", "[robust]") {
  SECTION("the slab test") {
    const Box box{{-1, -2, -3}, {1, 2, 3}};
    auto hit = oracle::intersect_box({{0, -10, 0}, {0, 1, 0}}, box);
    REQUIRE(hit);
    CHECK(hit->t_near == 8.0);
    CHECK(hit->t_far == 12.0);
    // A ray in a face plane is inside that slab; one just outside misses.
    CHECK(oracle::intersect_box({{1, -10, 0}, {0, 1, 0}}, box));
    CHECK_FALSE(oracle::intersect_box({{1.0000001, -10, 0}, {0, 1, 0}}, box));
    // Crossing an edge only (enters the x slab where it leaves the y slab):
    // t_far == t_near is a miss.
    CHECK_FALSE(oracle::intersect_box({{-5, -2, 0}, glm::normalize(glm::dvec3{1, 1, 0})}, box));
    // Inside: t_near < 0.
    hit = oracle::intersect_box({{0, 0, 0}, {0, 0, 1}}, box);
    REQUIRE(hit);
    CHECK(hit->t_near == -3.0);
    CHECK(hit->t_far == 3.0);
  }
  SECTION("clamp-to-edge trilinear sampling") {
    Volume v;
    v.dims = {2, 1, 1};
    v.value_min = 0.0;
    v.value_max = 255.0;
    v.voxels = {std::byte{0}, std::byte{255}};
    CHECK(oracle::sample_volume(v, {0.25, 0.5, 0.5}) == 0.0);   // first texel centre
    CHECK(oracle::sample_volume(v, {0.75, 0.5, 0.5}) == 1.0);   // second texel centre
    CHECK(oracle::sample_volume(v, {0.5, 0.5, 0.5}) == 0.5);
    CHECK(oracle::sample_volume(v, {0.0, 0.0, 1.0}) == 0.0);    // clamped outer half voxel
    CHECK(oracle::sample_volume(v, {-3.0, 7.0, 0.5}) == 0.0);
    CHECK(oracle::sample_volume(v, {1.5, 0.5, 0.5}) == 1.0);
    CHECK(oracle::sample_volume(v, {0.375, 0.5, 0.5}) == Approx(0.25));
    // Gradient: one voxel either side, in normalised units per world unit.
    v.spacing = {2.0, 1.0, 1.0};
    const glm::dvec3 g = oracle::gradient(v, {0.5, 0.5, 0.5});
    CHECK(g.x == Approx(0.25));  // (1 - 0) / (2 * 2)
    CHECK(g.y == 0.0);
    CHECK(g.z == 0.0);
  }
  SECTION("the TF table is exact at entries and linear between them") {
    const TransferFunction tf = preset_or_fail("ml");
    oracle::OracleOptions o;
    o.use_table = true;
    const oracle::TransferLookup table(tf, o);
    CHECK(table.uses_table());
    for (int i : {0, 100, 511, 1023}) {
      const double v = i / 1023.0;
      CHECK(glm::length(table(v) - tf.evaluate(v)) < 1e-7);  // float entries
    }
    // Kink at 0.5 (alpha slope +4 -> -4): table error 8 / (4 * 1023).
    CHECK(table_error(tf) == Approx(8.0 / (4.0 * 1023.0)).epsilon(0.02));
    CHECK(table_error(preset_or_fail("grey")) < 1e-7);
  }
  SECTION("opacity correction, shading, compositing") {
    CHECK(oracle::correct_opacity(1.0, 0.3, 1.0) == 1.0);
    CHECK(oracle::correct_opacity(0.0, 0.3, 1.0) == 0.0);
    CHECK(oracle::correct_opacity(0.5, 2.0, 1.0) == Approx(0.75));
    CHECK(oracle::correct_opacity(0.5, 0.5, 1.0) == Approx(1.0 - std::sqrt(0.5)));
    const Lighting l;
    const glm::dvec3 c{0.5, 0.2, 1.0};
    CHECK(oracle::shade(c, {0, 0, 1e-9}, {0, 0, 1}, l, 1e-6) == c);  // flat: unchanged
    const glm::dvec3 lit = oracle::shade(c, {0, 0, -3}, {0, 0, 1}, l, 1e-6);  // two-sided
    CHECK(lit.r == Approx(0.5 * (l.ambient + l.diffuse) + l.specular));
    oracle::Accumulator acc;
    oracle::composite(acc, {1, 0, 0}, 0.5);
    oracle::composite(acc, {0, 1, 0}, 0.5);
    CHECK(acc.opacity == 0.75);
    CHECK(acc.colour == glm::dvec3(0.5, 0.25, 0.0));
  }
}

TEST_CASE("Oracle: bit-identical for any thread count", "[robust]") {
  const Volume vol = load_or_fail("ml:16");
  const TransferFunction tf = preset_or_fail("ml");
  oracle::OracleOptions one, three;
  one.threads = 1;
  three.threads = 3;
  const TileView view{70, 50, {9, 7, 41, 30}};
  RenderParams p = plain(true);
  p.image_factor = 2.5;
  const auto a = oracle::render_oracle(vol, tf, orbit(vol, 30, 20), view, p, one);
  const auto b = oracle::render_oracle(vol, tf, orbit(vol, 30, 20), view, p, three);
  CHECK(a.colour == b.colour);
  CHECK(a.opacity == b.opacity);
  CHECK(a.stats.samples == b.stats.samples);
  CHECK(a.width == 41);
  CHECK(a.height == 30);
}

// ---- GPU against the oracle ---------------------------------------------------

TEST_CASE("GPU matches the oracle: ml, sphere, jet at orbit 30,20, shading on and off", "[robust]") {
  const std::string spec = GENERATE(as<std::string>{}, "ml:32", "sphere:32", "jet:64x32x32");
  const bool shading = GENERATE(false, true);
  const Volume vol = load_or_fail(spec);
  const TransferFunction tf = preset_or_fail(default_preset_for(spec));
  compare_all(vol, tf, orbit(vol, 30, 20), whole_image(96, 96), plain(shading),
              spec + (shading ? " shaded" : " unshaded"));
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("GPU matches the oracle: anisotropic spacing, image factor 2.5, a tile", "[robust]") {
  // Spacing enters the box, the reference step, the gradient's per-axis
  // scale and the flat threshold; the factor and the tile the upscale.
  Volume vol = load_or_fail("jet:64x32x32");
  vol.spacing = {0.5, 1.0, 1.5};
  vol.description = "jet:64x32x32";
  const TransferFunction tf = preset_or_fail("jet");
  RenderParams p = plain(true);
  compare_all(vol, tf, orbit(vol, 30, 20), whole_image(96, 96), p, "jet anisotropic");
  p.image_factor = 2.5;
  compare_all(vol, tf, orbit(vol, 30, 20), {96, 80, {13, 9, 50, 41}}, p, "jet anisotropic f2.5 tile");
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("GPU matches the oracle: a coloured background behind partial opacity", "[robust]") {
  // Final colour = C + (1 - A) background: visible only off black.
  const Volume vol = load_or_fail("sphere:32");
  RenderParams p = plain(true);
  p.background = {0.2, 0.45, 0.65};  // no channel at a rounding tie (0.7 * 255 = 178.5)
  compare_all(vol, preset_or_fail("grey"), orbit(vol, 30, 20), whole_image(96, 96), p, "sphere on blue");
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("GPU matches the oracle either side of the flat-gradient threshold", "[robust]") {
  // Float32 ramps of 0.5 + slope * (x + y + z) voxels: |g| = sqrt(3) slope
  // per voxel, against the threshold 1e-6 per voxel. 3e-5 is lit (and would
  // not be under a threshold of 1e-4), 2e-7 keeps the unlit colour. Texel
  // rounding (ulp 6e-8 at 0.5) changes a 2-voxel difference of 6e-5 by 0.1 %,
  // too little to move the normal by more than the float32 allowance; at
  // 6e-6 it is 1 % and measured 0.558 levels: near-flat normals are as
  // precise as the texels' ulp over the gradient allows.
  const auto ramp = [](double slope) {
    Volume v;
    v.dims = {16, 16, 16};
    v.type = VoxelType::Float32;
    v.value_min = 0.0;
    v.value_max = 1.0;
    v.voxels.resize(v.voxel_count() * sizeof(float));
    std::size_t i = 0;
    for (std::uint32_t z = 0; z < 16; ++z)
      for (std::uint32_t y = 0; y < 16; ++y)
        for (std::uint32_t x = 0; x < 16; ++x, ++i) {
          const auto value = static_cast<float>(0.5 + slope * (x + y + z));
          std::memcpy(v.voxels.data() + i * sizeof(float), &value, sizeof(float));
        }
    v.description = "ramp " + std::to_string(slope);
    return v;
  };
  const TransferFunction grey = preset_or_fail("grey");
  const auto view = whole_image(64, 64);
  const Volume lit = ramp(3e-5);
  const Volume unlit = ramp(2e-7);
  const Camera cam = orbit(lit, 30, 20);
  const Run a = run(lit, grey, cam, view, plain(true), true, "ramp 3e-5 shaded");
  const Run b = run(unlit, grey, cam, view, plain(true), true, "ramp 2e-7 shaded");
  check_float_path(a, 0.0, lit.description);
  check_float_path(b, 0.0, unlit.description);
  CHECK(compare(a.gpu.image, b.gpu.image).max_abs > 20);
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("GPU matches the oracle on axis-aligned and grazing views", "[robust]") {
  // 95 x 95: the centre column and row have ndc exactly 0, so their rays have
  // direction components exactly 0 (the slab-parallel branch) and at
  // orbit 0,0 the centre ray runs along the y axis through the box centre.
  const auto view = whole_image(95, 95);
  const TransferFunction grey = preset_or_fail("grey");
  SECTION("sphere and a constant volume, orbit 0,0 / 90,0 / 0,90 / 45,0 / 45,35.26") {
    const std::string which = GENERATE(as<std::string>{}, "sphere", "constant");
    const Volume vol = which == "sphere" ? load_or_fail("sphere:32") : constant_volume(24, 128);
    constexpr std::array<std::array<double, 2>, 5> views{{{0, 0}, {90, 0}, {0, 90}, {45, 0}, {45, 35.26}}};
    for (const auto& [az, el] : views) {
      for (bool shading : {false, true}) {
        compare_all(vol, grey, orbit(vol, az, el), view, plain(shading),
                    vol.description + " orbit " + std::to_string(int(az)) + "," + std::to_string(int(el)) +
                        (shading ? " shaded" : ""));
      }
    }
  }
  SECTION("rays in a face plane and along an edge") {
    // Eye in the plane x = box.max.x (and z = box.max.z): the centre column
    // (row) of rays lies exactly in that face (edge), inside the closed slab.
    const Volume vol = load_or_fail("sphere:32");
    const Box box = centred_box(vol.extent());
    for (const glm::dvec3 eye : {glm::dvec3{box.max.x, -100.0, 0.0}, glm::dvec3{box.max.x, -100.0, box.max.z},
                                 glm::dvec3{box.min.x, -40.0, box.min.z}}) {
      const Camera cam = look_at(eye, eye + glm::dvec3{0, 1, 0}, {0, 0, 1}, 30.0);
      for (bool shading : {false, true}) {
        const std::string what = "sphere eye at x " + std::to_string(int(eye.x)) + ", z " +
                                 std::to_string(int(eye.z)) + (shading ? " shaded" : "");
        compare_all(vol, grey, cam, view, plain(shading), what);
        // The centre ray itself: the oracle samples the face and GPU agrees.
        const oracle::OracleRay centre = oracle::trace_ray(vol, grey, cam, view, plain(shading), 47, 47);
        CHECK(centre.entered);
      }
    }
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("GPU matches the oracle with the camera inside the volume", "[robust]") {
  const std::string spec = GENERATE(as<std::string>{}, "ml:32", "sphere:32");
  const Volume vol = load_or_fail(spec);
  const TransferFunction tf = preset_or_fail(default_preset_for(spec));
  const auto view = whole_image(96, 96);
  const Box box = centred_box(vol.extent());
  for (bool shading : {false, true}) {
    for (double dist : {0.1, 0.01}) {
      const Camera cam = orbit(vol, 30, 20, dist);
      const bool inside = glm::all(glm::lessThan(glm::abs(cam.eye), box.max));
      REQUIRE(inside);
      compare_all(vol, tf, cam, view, plain(shading),
                  spec + " inside dist " + std::to_string(dist) + (shading ? " shaded" : ""), kUnorm8Inside);
    }
    // The eye exactly at the centre: texture coordinate 0.5 at t = 0. The
    // sphere's rays are radial there, |n.l| = 1, so the default lighting
    // saturates to white; a dimmer light keeps the comparison meaningful.
    const Camera centre = look_at({0, 0, 0}, {0.3, 1.0, -0.2}, {0, 0, 1}, 60.0);
    RenderParams p = plain(shading);
    p.lighting = {0.3, 0.4, 0.2, 16.0};
    compare_all(vol, tf, centre, view, p, spec + " eye at the centre" + (shading ? " shaded" : ""), kUnorm8Inside);
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("ERT and ESS stay within their bounds of the oracle", "[robust]") {
  // ERT at 0.99 drops at most 1 % of the remaining light, emitted colour
  // <= ka + kd + ks = 1.3: 3.3 levels on top of the float32 bound. ESS with
  // backtracking misses only features thinner than the jump (sphere and jet
  // have none; see docs/raycaster.md): no extra allowance, tested here.
  const std::string spec = GENERATE(as<std::string>{}, "sphere:32", "jet:64x32x32");
  const Volume vol = float_copy(load_or_fail(spec));
  const TransferFunction tf = preset_or_fail(default_preset_for(spec));
  RenderParams p;  // ERT, ESS and backtracking on
  const Run r = run(vol, tf, orbit(vol, 30, 20), whole_image(96, 96), p, true, spec + " ert+ess");
  INFO(r.describe());
  if (exact_float_filter()) {
    CHECK(r.a.max_dev <= kRounding + kFloat32 + 0.01 * 1.3 * 255.0);
  } else {
    CHECK(r.a.max_abs <= unorm8_tolerance(spec).max_abs + 4);
  }
  CHECK(r.a.psnr >= 55.0);
  CHECK(r.gpu.counters->samples < r.ref.stats.samples);
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("lavapipe's UNORM8 filter returns 8-bit results", "[robust]") {
  // A 16 x 1 x 1 volume alternating 100 / 104 and a TF that spreads those
  // four levels over black..white (alpha 1): one sample per ray (sampleDist
  // 1000) shows the filtered value to 1/64 of a level. Float32 texels agree
  // with the oracle exactly; UNORM8 texels land on the five 8-bit levels
  // 100..104, so the filtered value is off by up to about half a level: the
  // precision the UNORM8 tolerances above rest on.
  Volume v;
  v.dims = {16, 1, 1};
  v.value_min = 0.0;
  v.value_max = 255.0;
  for (int i = 0; i < 16; ++i) v.voxels.push_back(std::byte(i % 2 ? 104 : 100));
  v.description = "ramp 100/104";
  const TransferFunction tf{"four levels",
                            {{0.0, {0, 0, 0, 1}}, {100.0 / 255, {0, 0, 0, 1}}, {104.0 / 255, {1, 1, 1, 1}},
                             {1.0, {1, 1, 1, 1}}}};
  RenderParams p = plain(false);
  p.sample_dist = 1000.0;
  const Camera cam = orbit(v, 0, 0);
  const auto view = whole_image(256, 256);
  oracle::OracleOptions o;
  o.use_table = true;
  const auto ref = oracle::render_oracle(v, tf, cam, view, p, o);
  const auto row = [&](const ImageRGBA8& img, std::uint32_t x) { return double(img.at(x, 128)[0]); };

  const FrameResult f = render_or_fail(caster_with(float_copy(v), tf), cam, view, p);
  const FrameResult u = render_or_fail(caster_with(v, tf), cam, view, p);
  double float_dev = 0.0, unorm8_dev = 0.0;
  std::size_t covered = 0;
  for (std::uint32_t x = 0; x < 256; ++x) {
    const double exact = 255.0 * ref.colour[128 * 256 + x].r;
    if (ref.opacity[128 * 256 + x] < 1.0) continue;  // outside the box
    ++covered;
    float_dev = std::max(float_dev, std::abs(row(f.image, x) - exact));
    // In value levels: the TF maps 4 levels to 255.
    unorm8_dev = std::max(unorm8_dev, std::abs(row(u.image, x) - exact) * 4.0 / 255.0);
  }
  INFO(covered << " pixels; float32 texels within " << float_dev << " output levels, UNORM8 within "
               << unorm8_dev << " value levels");
  if (report_enabled()) std::printf("UNORM8 probe: float32 dev %.3f, unorm8 dev %.3f value levels\n", float_dev, unorm8_dev);
  REQUIRE(covered > 200);
  CHECK(float_dev <= kRounding + kFloat32);
  if (exact_float_filter()) {
    CHECK(unorm8_dev <= 0.55);
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Squarings for a power-of-two shininess match pow", "[robust]") {
  // shininess 2^k compiles to k squarings (display/shader_variant.hpp); the
  // general path is pow's exp2(log2). Both against each other and the oracle,
  // on a shaded ml with highlights, default levers (precomputed gradients).
  const Volume vol = load_or_fail("ml:32");
  const TransferFunction tf = preset_or_fail("ml");
  RayCaster& caster = caster_with(vol, tf);
  const auto view = whole_image(96, 96);
  for (double shininess : {1.0, 8.0, 32.0, 256.0}) {
    RenderParams p;
    p.lighting.shininess = shininess;
    p.lighting.specular = 1.0;  // highlights large enough to see a difference
    RenderOptions general;
    general.general_shininess = true;
    const FrameResult squared = render_or_fail(caster, orbit(vol, 30, 20), view, p);
    const FrameResult powed = render_or_fail(caster, orbit(vol, 30, 20), view, p, general);
    const ImageDiff d = compare(squared.image, powed.image);
    INFO("shininess " << shininess << ": max difference " << d.max_abs << ", " << d.differing_pixels
                      << " pixels differ");
    CHECK(d.max_abs <= 1);
    REQUIRE(squared.counters);
    REQUIRE(powed.counters);
    CHECK(squared.counters->samples == powed.counters->samples);
  }
  // Shading through the oracle's float64 pow, default levers aside: plain params.
  for (double shininess : {4.0, 64.0}) {
    RenderParams p = plain(true);
    p.lighting.shininess = shininess;
    p.lighting.specular = 1.0;
    compare_all(vol, tf, orbit(vol, 30, 20), view, p, "ml:32 shininess " + std::to_string(shininess));
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Shininess below 1 is rejected, and a normal perpendicular to the ray has no highlight", "[robust]") {
  // Was a known issue: RenderParams accepted shininess 0, and at |n.l| = 0
  // exactly the shader evaluated pow(0.0, 0.0), which GLSL leaves undefined
  // (lavapipe returned 0, the oracle like C's pow 1: 64 against 153 at the
  // centre pixel below). Fixed twice over: validate() asks for shininess in
  // [1, 1000], and the shader gives |n.l| = 0 no highlight without calling
  // pow, the limit of x^y for y > 0. Reproducer: a 2 x 1 x 1 ramp along x
  // under the opaque TF, eye on the y axis, 9 x 9: the centre ray runs along
  // +y, the gradient along x.
  Volume v;
  v.dims = {2, 1, 1};
  v.value_min = 0.0;
  v.value_max = 255.0;
  v.voxels = {std::byte{0}, std::byte{255}};
  v.description = "x ramp";
  const TransferFunction tf = preset_or_fail("opaque");
  const Camera cam = look_at({0, -10, 0}, {0, 0, 0}, {0, 0, 1}, 30.0);
  const auto view = whole_image(9, 9);
  RayCaster& caster = caster_with(v, tf);
  for (double bad : {0.0, 0.5, -1.0}) {
    RenderParams p = plain(true);
    p.lighting.shininess = bad;
    const auto s = validate(p);
    REQUIRE_FALSE(s.ok());
    CHECK_THAT(s.error().message, Catch::Contains("shininess") && Catch::Contains("[1, 1000]"));
    CHECK_FALSE(caster.render(cam, view, p).ok());
  }
  for (double shininess : {1.0, 1.5, 32.0}) {
    RenderParams p = plain(true);
    p.lighting.shininess = shininess;
    const FrameResult g = render_or_fail(caster, cam, view, p);
    const ImageRGBA8 ref = oracle::to_rgba8(oracle::render_oracle(v, tf, cam, view, p));
    INFO("shininess " << shininess << ", centre pixel: GPU " << int(g.image.at(4, 4)[0]) << ", oracle "
                      << int(ref.at(4, 4)[0]));
    CHECK(ref.at(4, 4)[0] == 64);  // ambient only: 0.25 * 255
    CHECK(compare(g.image, ref).max_abs == 0);
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}
