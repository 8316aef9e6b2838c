// The performance levers of issue 8: the occupancy grid and precomputed
// gradients. The grid must never change an image; precomputed gradients must
// stay close to the paper's central differences.
#include <algorithm>
#include <array>
#include <cmath>

#include "common/camera.hpp"
#include "common/image_quality.hpp"
#include "display/gradient_volume.hpp"
#include "display/occupancy_grid.hpp"
#include "display/shader_variant.hpp"
#include "tests/display/gpu_fixture.hpp"

using namespace voltune;
using namespace voltune::test;

namespace {

Camera orbit_of(const Volume& vol, double az, double el, double dist = 1.0) {
  return orbit_camera(centred_box(vol.extent()), az, el, dist);
}

RenderParams no_skipping() {
  RenderParams p;
  p.ess = p.adaptive = p.ess_grid = false;
  return p;
}

}  // namespace

TEST_CASE("The occupancy grid leaves every image bit-identical and takes fewer samples", "[display.levers]") {
  // Views chosen to be hard for brick traversal: oblique, axis-aligned (rays
  // parallel to brick faces), grazing the box, and a camera inside the volume.
  auto spec = GENERATE(as<std::string>{}, "ml:64", "jet:96x48x48", "sphere:40");
  const Volume vol = load_or_fail(spec);
  RayCaster& caster = caster_with(vol, preset_or_fail(default_preset_for(spec)));
  struct View { double az, el, dist; };
  for (const View v : {View{30, 20, 1.0}, View{0, 0, 1.0}, View{90, 0, 1.0}, View{45, 89.9, 1.0},
                       View{30, 20, 0.2}, View{10, 5, 0.55}}) {
    const Camera cam = orbit_of(vol, v.az, v.el, v.dist);
    RenderParams plain = no_skipping();
    RenderParams grid = plain;
    grid.ess_grid = true;
    const auto view = whole_image(97, 83);
    const FrameResult a = render_or_fail(caster, cam, view, plain);
    const FrameResult b = render_or_fail(caster, cam, view, grid);
    INFO(spec << " az " << v.az << " el " << v.el << " dist " << v.dist << ": samples " << a.counters->samples
              << " -> " << b.counters->samples);
    CHECK(b.variant.variant.ess_grid);
    CHECK(b.image == a.image);
    CHECK(b.counters->non_empty == a.counters->non_empty);  // every sample with opacity > 0 is still taken
    CHECK(b.counters->samples <= a.counters->samples);
  }
  // On the oblique view the grid must really skip something (the sphere's
  // grey ramp is visible almost everywhere it has matter).
  if (spec == "sphere:40") return;
  const FrameResult a = render_or_fail(caster, orbit_of(vol, 30, 20), whole_image(64, 64), no_skipping());
  RenderParams grid = no_skipping();
  grid.ess_grid = true;
  const FrameResult b = render_or_fail(caster, orbit_of(vol, 30, 20), whole_image(64, 64), grid);
  CHECK(b.counters->samples < a.counters->samples);
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("The occupancy grid follows transfer-function changes", "[display.levers]") {
  const Volume vol = load_or_fail("ml:48");
  RayCaster& caster = caster_with(vol, preset_or_fail("ml"));
  const Camera cam = orbit_of(vol, 30, 20);
  RenderParams grid = no_skipping();
  grid.ess_grid = true;
  // Switching to an opaque TF after "ml" must not keep ml's empty bricks.
  caster.set_transfer_function(preset_or_fail("grey"));
  const FrameResult a = render_or_fail(caster, cam, whole_image(64, 64), no_skipping());
  const FrameResult b = render_or_fail(caster, cam, whole_image(64, 64), grid);
  CHECK(b.image == a.image);
  caster.set_transfer_function(preset_or_fail("ml"));
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Empty bricks hold no voxel whose value the transfer function makes visible", "[display.levers]") {
  // Brute force over every voxel of each brick's footprint (brick +- 1 voxel).
  const Volume vol = load_or_fail("jet:40x24x20");
  for (const char* preset : {"jet", "ml", "ct-bone"}) {
    const auto table = preset_or_fail(preset).bake(kTransferFunctionSize);
    const BrickRanges r = compute_brick_ranges(vol, {});
    const auto occupied = classify_bricks(r, table);
    REQUIRE(occupied.size() == std::size_t{(40 + kBrickSize - 1) / kBrickSize} * ((24 + kBrickSize - 1) / kBrickSize) *
                                    ((20 + kBrickSize - 1) / kBrickSize));
    std::size_t empty = 0;
    for (std::uint32_t bz = 0; bz < r.bricks[2]; ++bz)
      for (std::uint32_t by = 0; by < r.bricks[1]; ++by)
        for (std::uint32_t bx = 0; bx < r.bricks[0]; ++bx) {
          const std::size_t b = (std::size_t{bz} * r.bricks[1] + by) * r.bricks[0] + bx;
          if (occupied[b]) continue;
          ++empty;
          const auto lo = [](std::uint32_t i) { return i * kBrickSize == 0 ? 0u : i * kBrickSize - 1; };
          const auto hi = [](std::uint32_t i, std::uint32_t n) { return std::min(i * kBrickSize + kBrickSize + 1, n - 1); };
          for (std::uint32_t z = lo(bz); z <= hi(bz, vol.dims[2]); ++z)
            for (std::uint32_t y = lo(by); y <= hi(by, vol.dims[1]); ++y)
              for (std::uint32_t x = lo(bx); x <= hi(bx, vol.dims[0]); ++x) {
                const double v = vol.normalised(x, y, z) * (kTransferFunctionSize - 1);
                const auto i0 = static_cast<std::size_t>(std::floor(v));
                const auto i1 = std::min<std::size_t>(i0 + 1, kTransferFunctionSize - 1);
                INFO(preset << " brick " << bx << "," << by << "," << bz << " voxel " << x << "," << y << "," << z);
                REQUIRE(table[i0].a == 0.0f);
                REQUIRE(table[i1].a == 0.0f);
              }
        }
    INFO(preset << ": " << empty << " of " << occupied.size() << " bricks empty");
    if (std::string(preset) == "jet") CHECK(empty > 0);  // the jet's surroundings are transparent
  }
}

TEST_CASE("Precomputed gradients decode to the central differences at the voxels", "[display.levers]") {
  SECTION("uint8: within half a quantum, flat regions exactly 0") {
    const Volume vol = load_or_fail("ml:16");
    const PackedGradients g = build_packed_gradients(vol, {});
    REQUIRE(g.format == VK_FORMAT_R8G8B8A8_UNORM);
    REQUIRE(g.texels.size() == vol.voxel_count() * 4);
    double m = 0.0;  // the largest difference sets the quantum
    const auto diff = [&](std::uint32_t x, std::uint32_t y, std::uint32_t z) {
      const auto c = [](std::uint32_t i, std::uint32_t n, int d) {
        return static_cast<std::uint32_t>(std::clamp<int>(static_cast<int>(i) + d, 0, static_cast<int>(n) - 1));
      };
      return std::array<double, 3>{
          vol.normalised(c(x, 16, 1), y, z) - vol.normalised(c(x, 16, -1), y, z),
          vol.normalised(x, c(y, 16, 1), z) - vol.normalised(x, c(y, 16, -1), z),
          vol.normalised(x, y, c(z, 16, 1)) - vol.normalised(x, y, c(z, 16, -1))};
    };
    for (std::uint32_t z = 0; z < 16; ++z)
      for (std::uint32_t y = 0; y < 16; ++y)
        for (std::uint32_t x = 0; x < 16; ++x)
          for (double d : diff(x, y, z)) m = std::max(m, std::abs(d));
    const double quantum = m / 127.0;
    for (std::uint32_t z = 0; z < 16; ++z)
      for (std::uint32_t y = 0; y < 16; ++y)
        for (std::uint32_t x = 0; x < 16; ++x) {
          const std::size_t i = (std::size_t{z} * 16 + y) * 16 + x;
          const auto d = diff(x, y, z);
          for (int a = 0; a < 3; ++a) {
            const double enc = std::to_integer<int>(g.texels[i * 4 + a]) / 255.0;
            REQUIRE(std::abs(enc * static_cast<double>(g.scale) + static_cast<double>(g.bias) - d[a]) <= 0.5 * quantum + 1e-6);
          }
          REQUIRE(g.texels[i * 4 + 3] == vol.voxels[i]);  // the value itself, untouched
        }
  }
  SECTION("a constant volume decodes to zero gradients, below the shader's flat-gradient threshold") {
    Volume vol;
    vol.dims = {4, 4, 4};
    vol.voxels.assign(64, std::byte{77});
    const PackedGradients g = build_packed_gradients(vol, {});
    for (std::size_t i = 0; i < 64; ++i)
      for (int a = 0; a < 3; ++a) {
        CHECK(std::to_integer<int>(g.texels[i * 4 + a]) == 128);
        // The shader treats |difference| < 2e-6 per voxel as flat (value_map.w).
        CHECK(std::abs(128.0f / 255.0f * g.scale + g.bias) < 1e-6f);
      }
  }
}

TEST_CASE("Precomputed gradients shade close to central differences", "[display.levers]") {
  // Trilinear interpolation of voxel gradients is not the gradient of the
  // trilinear field; on smooth data the images agree closely (measured:
  // docs/performance.md). Without shading the variants are identical.
  auto spec = GENERATE(as<std::string>{}, "ml:64", "jet:96x48x48");
  const Volume vol = load_or_fail(spec);
  RayCaster& caster = caster_with(vol, preset_or_fail(default_preset_for(spec)));
  RenderParams central;
  central.gradients = GradientSource::Central;
  RenderParams pre = central;
  pre.gradients = GradientSource::Precomputed;
  const auto view = whole_image(128, 128);
  const FrameResult a = render_or_fail(caster, orbit_of(vol, 30, 20), view, central);
  const FrameResult b = render_or_fail(caster, orbit_of(vol, 30, 20), view, pre);
  REQUIRE_FALSE(a.variant.variant.pregrad);
  REQUIRE(b.variant.variant.pregrad);
  const auto q = compare_images(b.image, a.image);
  REQUIRE(q.ok());
  INFO(spec << ": PSNR " << q->psnr << " dB, MS-SSIM " << q->msssim.mssim);
  CHECK(q->psnr >= 30.0);
  CHECK(q->msssim.mssim >= 0.98);
  CHECK(b.counters->samples == a.counters->samples);  // same march, only the gradient differs
  CHECK(caster.memory_use().gradient_bytes == vol.voxel_count() * 4);
  central.shading = pre.shading = false;
  const FrameResult c = render_or_fail(caster, orbit_of(vol, 30, 20), view, central);
  const FrameResult d = render_or_fail(caster, orbit_of(vol, 30, 20), view, pre);
  CHECK_FALSE(d.variant.variant.pregrad);  // nothing to shade: the scalar texture
  CHECK(c.image == d.image);
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Precomputed gradients over the memory budget fall back to central differences, with a note", "[display.levers]") {
  const TransferFunction tf = preset_or_fail("ml");
  RenderParams p;
  p.gradients = GradientSource::Precomputed;
  const VariantChoice over = choose_variant(p, tf, {true, 1000, 999});
  CHECK_FALSE(over.variant.pregrad);
  REQUIRE(over.notes.size() == 1);
  CHECK(over.notes[0].find("budget") != std::string::npos);
  CHECK(choose_variant(p, tf, {true, 1000, 1000}).variant.pregrad);
  p.gradients = GradientSource::Auto;
  const VariantChoice auto_over = choose_variant(p, tf, {true, 1000, 999});
  CHECK_FALSE(auto_over.variant.pregrad);
  CHECK(auto_over.notes.empty());  // auto asked for nothing it did not get
  p.gradients = GradientSource::Central;
  CHECK_FALSE(choose_variant(p, tf, {true, 1000, 1000}).variant.pregrad);
}

TEST_CASE("Split search and composite loops take the same samples in the same order", "[display.levers]") {
  auto spec = GENERATE(as<std::string>{}, "ml:64", "jet:96x48x48");
  const Volume vol = load_or_fail(spec);
  RayCaster& caster = caster_with(vol, preset_or_fail(default_preset_for(spec)));
  const auto view = whole_image(96, 96);
  for (const double dist : {1.0, 0.3}) {
    const Camera cam = orbit_of(vol, 30, 20, dist);
    RenderOptions split;
    split.split_loop = true;
    const FrameResult a = render_or_fail(caster, cam, view, {}, {});
    const FrameResult b = render_or_fail(caster, cam, view, {}, split);
    INFO(spec << " dist " << dist);
    CHECK(a.image == b.image);
    CHECK(a.counters->samples == b.counters->samples);
    CHECK(a.counters->non_empty == b.counters->non_empty);
    CHECK(a.counters->iterations == b.counters->iterations);
    CHECK(a.counters->ert_rays == b.counters->ert_rays);
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Brick distances are the Chebyshev distance to the nearest occupied brick", "[display.levers]") {
  const std::array<std::uint32_t, 3> bricks{7, 5, 4};
  std::vector<std::uint32_t> occupied(7 * 5 * 4, 0u);
  SECTION("none occupied: every brick says so") {
    for (auto d : brick_distances(occupied, bricks)) CHECK(d == kNoOccupiedBrick);
  }
  SECTION("a few occupied: brute force agrees") {
    occupied[(0 * 5 + 0) * 7 + 0] = 1;
    occupied[(3 * 5 + 2) * 7 + 6] = 1;
    occupied[(1 * 5 + 4) * 7 + 3] = 1;
    const auto d = brick_distances(occupied, bricks);
    for (int z = 0; z < 4; ++z)
      for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 7; ++x) {
          std::uint32_t best = kNoOccupiedBrick;
          for (int Z = 0; Z < 4; ++Z)
            for (int Y = 0; Y < 5; ++Y)
              for (int X = 0; X < 7; ++X)
                if (occupied[(static_cast<std::size_t>(Z) * 5 + Y) * 7 + X]) {
                  const int c = std::max({std::abs(X - x), std::abs(Y - y), std::abs(Z - z)});
                  best = std::min(best, static_cast<std::uint32_t>(c));
                }
          INFO("brick " << x << "," << y << "," << z);
          CHECK(d[(static_cast<std::size_t>(z) * 5 + y) * 7 + x] == best);
        }
  }
}

TEST_CASE("The opacity table takes the same samples as the per-sample formula, within its stated bound",
          "[display.levers]") {
  // Whole segments read alpha baked for the step, a ray's shorter last
  // segment the exact formula (docs/raycaster.md); nothing else changes.
  auto spec = GENERATE(as<std::string>{}, "ml:64", "jet:96x48x48", "sphere:40");
  const Volume vol = load_or_fail(spec);
  RayCaster& caster = caster_with(vol, preset_or_fail(default_preset_for(spec)));
  const Camera cam = orbit_of(vol, 30, 20);
  const auto view = whole_image(96, 80);
  for (const double sd : {0.25, 0.5, 1.0, 2.5}) {
    RenderParams exact = no_skipping();
    exact.ert = false;  // no threshold decisions: identical samples
    exact.sample_dist = sd;
    exact.opacity_table = false;
    RenderParams table = exact;
    table.opacity_table = true;
    const FrameResult a = render_or_fail(caster, cam, view, exact);
    const FrameResult b = render_or_fail(caster, cam, view, table);
    const ImageDiff d = compare(b.image, a.image);
    INFO(spec << " sampleDist " << sd << ": max " << d.max_abs << " levels, PSNR " << d.psnr << " dB, "
              << d.differing_pixels << " pixels differ");
    std::printf("opacity table %s sampleDist %.2f: max %d levels, PSNR %.1f dB, %zu of %zu pixels differ\n",
                spec.c_str(), sd, d.max_abs, d.psnr, static_cast<std::size_t>(d.differing_pixels),
                static_cast<std::size_t>(view.tile.width) * view.tile.height);
    CHECK_FALSE(a.variant.variant.opacity_table);
    CHECK(b.variant.variant.opacity_table);
    CHECK(b.counters->samples == a.counters->samples);
    CHECK(b.counters->non_empty == a.counters->non_empty);
    // Measured: at most 1 level in 1 of 7680 pixels (ml:64, sampleDist 0.5).
    CHECK(d.max_abs <= 1);
    CHECK(d.psnr >= 70.0);
    // The baked half follows the step: back at this step after another, the
    // same image bit for bit.
    RenderParams other = table;
    other.sample_dist = sd * 1.7;
    render_or_fail(caster, cam, view, other);
    CHECK(render_or_fail(caster, cam, view, table).image == b.image);
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Pre-integration tables are cached per sampleDist and dropped with the transfer function",
          "[display.levers]") {
  // A controller moving between a few steps must not rebuild the table each
  // frame, and a TF edit must never leave an old table in use.
  const Volume vol = load_or_fail("ml:64");
  const TransferFunction tf = preset_or_fail(default_preset_for("ml:64"));
  RayCaster& caster = caster_with(vol, tf);
  const Camera cam = orbit_of(vol, 30, 20);
  const auto view = whole_image(64, 48);
  RenderParams p;
  p.preintegrated = true;
  const auto image_at = [&](double sd) {
    p.sample_dist = sd;
    return render_or_fail(caster, cam, view, p).image;
  };
  const std::size_t before = caster.memory_use().preintegration_builds;
  const ImageRGBA8 first = image_at(0.5);
  const ImageRGBA8 second = image_at(1.5);
  CHECK(caster.memory_use().preintegration_builds == before + 2);
  CHECK(caster.memory_use().preintegration_build_ms > 0.0);
  // Back and forth: the cached tables, the same images bit for bit.
  CHECK(image_at(0.5) == first);
  CHECK(image_at(1.5) == second);
  CHECK(caster.memory_use().preintegration_builds == before + 2);
  // A different TF: rebuilt, and the image changes.
  TransferFunction brighter = tf;
  for (TfPoint& pt : brighter.points) pt.rgba.a = std::min(1.0, pt.rgba.a * 3.0);
  brighter.name = "brighter";
  caster.set_transfer_function(brighter);
  CHECK_FALSE(image_at(1.5) == second);
  CHECK(caster.memory_use().preintegration_builds == before + 3);
  caster.set_transfer_function(tf);
  CHECK(image_at(1.5) == second);
  REQUIRE_NO_VALIDATION_MESSAGES();
}
