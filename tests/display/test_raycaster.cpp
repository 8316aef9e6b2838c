#include <catch2/catch.hpp>

#include <algorithm>

#include "common/camera.hpp"
#include "common/volume_io.hpp"
#include "tests/display/gpu_fixture.hpp"

using namespace voltune;
using namespace voltune::test;

namespace {

Camera orbit(const Volume& v, double az, double el, double dist = 1.0) {
  return orbit_camera(centred_box(v.extent()), az, el, dist);
}

struct Bounds {
  std::uint32_t x0 = ~0u, y0 = ~0u, x1 = 0, y1 = 0;
  std::uint32_t width() const { return x1 >= x0 ? x1 - x0 + 1 : 0; }
  std::uint32_t height() const { return y1 >= y0 ? y1 - y0 + 1 : 0; }
};

// Bounding box of the pixels that differ from the (black) background.
Bounds foreground(const ImageRGBA8& image) {
  Bounds b;
  for (std::uint32_t y = 0; y < image.height; ++y) {
    for (std::uint32_t x = 0; x < image.width; ++x) {
      const auto* p = image.at(x, y);
      if (p[0] + p[1] + p[2] > 6) {
        b.x0 = std::min(b.x0, x), b.y0 = std::min(b.y0, y);
        b.x1 = std::max(b.x1, x), b.y1 = std::max(b.y1, y);
      }
    }
  }
  return b;
}

}  // namespace

TEST_CASE("A render is not blank and is bit-identical run to run", "[display.raycaster]") {
  const Volume vol = load_or_fail("ml:64");
  RayCaster& caster = caster_with(vol, preset_or_fail("ml"));
  const RenderParams params;
  const FrameResult a = render_or_fail(caster, orbit(vol, 30, 20), whole_image(160, 128), params);
  const FrameResult b = render_or_fail(caster, orbit(vol, 30, 20), whole_image(160, 128), params);
  CHECK(a.image.width == 160);
  CHECK(a.image.height == 128);
  CHECK(distinct_colours(a.image) > 500);
  CHECK(a.image == b.image);
  REQUIRE(a.counters.has_value());
  CHECK(a.counters->samples == b.counters->samples);
  CHECK(a.counters->rays > 0);
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Early ray termination stays within its bound of the full render", "[display.raycaster]") {
  // Stopping at opacity T drops at most (1 - T) of the remaining light: with
  // emitted colour at most ambient + diffuse + specular = 1.3, that is 0.013
  // of full scale = 3.3 levels, plus 1 for rounding: 4 levels per channel.
  const Volume vol = load_or_fail("ml:64");
  RayCaster& caster = caster_with(vol, preset_or_fail("ml"));
  RenderParams with;
  with.ess = false;
  RenderParams without = with;
  without.ert = false;
  const auto view = whole_image(128, 128);
  const FrameResult a = render_or_fail(caster, orbit(vol, 30, 20), view, with);
  const FrameResult b = render_or_fail(caster, orbit(vol, 30, 20), view, without);
  const ImageDiff d = compare(a.image, b.image);
  CHECK(d.max_abs <= 4);
  CHECK(a.counters->ert_rays > 0);
  CHECK(b.counters->ert_rays == 0);
  CHECK(a.counters->samples < b.counters->samples);
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Empty-space skipping: exact at factor 1, close with backtracking on smooth data", "[display.raycaster]") {
  // With backtracking, only matter lying entirely between two transparent
  // samples n steps apart (a feature thinner than n * sampleDist voxels along
  // the ray) can be missed. The jet's and the sphere's structures are wider
  // than the 3-voxel jump: at least 60 dB, under 0.5 % of the pixels differ.
  auto spec = GENERATE(as<std::string>{}, "jet:96x48x48", "sphere:48");
  const Volume vol = load_or_fail(spec);
  RayCaster& caster = caster_with(vol, preset_or_fail(default_preset_for(spec)));
  RenderParams plain;
  plain.ert = false;
  plain.ess = false;
  RenderParams skipping = plain;
  skipping.ess = true;
  skipping.adaptive = true;
  const auto view = whole_image(128, 128);
  const FrameResult a = render_or_fail(caster, orbit(vol, 30, 20), view, plain);
  const FrameResult b = render_or_fail(caster, orbit(vol, 30, 20), view, skipping);
  const ImageDiff d = compare(a.image, b.image);
  INFO(spec << ": PSNR " << d.psnr << " dB, " << d.differing_pixels << " pixels differ, max " << d.max_abs);
  CHECK(d.psnr >= 60.0);
  CHECK(d.differing_pixels <= view.tile.width * view.tile.height / 200);
  CHECK(b.counters->samples < a.counters->samples);
  // A skip of one step is no skip: the same samples in the same order.
  skipping.ess_factor = 1;
  const FrameResult c = render_or_fail(caster, orbit(vol, 30, 20), view, skipping);
  CHECK(c.image == a.image);
  CHECK(c.counters->samples == a.counters->samples);
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Backtracking recovers what plain skipping misses on thin features", "[display.raycaster]") {
  // Marschner-Lobb on 64^3 has iso-bands about 2 voxels thick, thinner than
  // the 3-voxel jump: skipping alone loses many of them; backtracking
  // restores every band that a landing sample touches.
  const Volume vol = load_or_fail("ml:64");
  RayCaster& caster = caster_with(vol, preset_or_fail("ml"));
  RenderParams plain;
  plain.ert = false;
  plain.ess = false;
  RenderParams adaptive = plain;
  adaptive.ess = true;
  RenderParams skip_only = adaptive;
  skip_only.adaptive = false;
  const auto view = whole_image(128, 128);
  const Camera cam = orbit(vol, 30, 20);
  const FrameResult ref = render_or_fail(caster, cam, view, plain);
  const ImageDiff with = compare(ref.image, render_or_fail(caster, cam, view, adaptive).image);
  const ImageDiff without = compare(ref.image, render_or_fail(caster, cam, view, skip_only).image);
  INFO("PSNR with backtracking " << with.psnr << " dB, without " << without.psnr << " dB");
  CHECK(with.psnr > without.psnr + 3.0);
  CHECK(with.psnr >= 35.0);
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Counters compiled out leave the image unchanged", "[display.raycaster]") {
  const Volume vol = load_or_fail("ml:48");
  RayCaster& caster = caster_with(vol, preset_or_fail("ml"));
  const auto view = whole_image(96, 80);
  const FrameResult with = render_or_fail(caster, orbit(vol, 10, 40), view, {}, {true});
  const FrameResult without = render_or_fail(caster, orbit(vol, 10, 40), view, {}, {false});
  CHECK(with.image == without.image);
  CHECK(with.counters.has_value());
  CHECK_FALSE(without.counters.has_value());
  CHECK(without.variant.variant.name() == "shading+pregrad+ert+ess+adaptive+essGrid+opacityTable");
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("The scene drops effects it cannot use, without changing the image", "[display.raycaster]") {
  const Volume vol = load_or_fail("sphere:32");
  SECTION("an opaque transfer function has nothing to skip") {
    RayCaster& caster = caster_with(vol, preset_or_fail("opaque"));
    const FrameResult r = render_or_fail(caster, orbit(vol, 0, 0), whole_image(64, 64), {});
    CHECK_FALSE(r.variant.variant.ess);
    CHECK_FALSE(r.variant.variant.adaptive);
    CHECK(r.variant.variant.ert);
    CHECK_FALSE(r.variant.notes.empty());
    // Every ray stops at its first sample: alpha 1 is opaque at any step.
    CHECK(r.counters->samples == r.counters->rays);
  }
  SECTION("a fully transparent one shows the background only") {
    RayCaster& caster = caster_with(vol, preset_or_fail("transparent"));
    RenderParams p;
    p.background = {0.2, 0.4, 0.6};
    const FrameResult r = render_or_fail(caster, orbit(vol, 0, 0), whole_image(64, 64), p);
    CHECK_FALSE(r.variant.variant.shading);
    CHECK_FALSE(r.variant.variant.ert);
    CHECK(distinct_colours(r.image) == 1);
    CHECK(int{r.image.at(32, 32)[0]} == 51);
    CHECK(int{r.image.at(32, 32)[1]} == 102);
    CHECK(int{r.image.at(32, 32)[2]} == 153);
    CHECK(r.counters->non_empty == 0);
    CHECK(r.counters->ert_rays == 0);
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Anisotropic spacing stretches the volume box", "[display.raycaster]") {
  auto vol = load_or_fail("sphere:32");
  vol.spacing = {1.0, 1.0, 2.0};  // twice as tall as wide
  RayCaster& caster = caster_with(vol, preset_or_fail("opaque"));
  // Side view: x to the right, z up; the box fills the view vertically.
  const FrameResult r = render_or_fail(caster, orbit(vol, 0, 0, 1.5), whole_image(200, 200), {});
  const Bounds b = foreground(r.image);
  INFO("foreground " << b.width() << "x" << b.height());
  REQUIRE(b.width() > 10);
  CHECK(double(b.height()) / b.width() == Approx(2.0).epsilon(0.15));
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("The shared real scans render", "[display.raycaster]") {
  auto path = GENERATE(as<std::string>{}, "/headsq/quarter.nhdr", "/mrhead/HeadMRVolume.mhd");
  const Volume vol = load_or_fail(std::string(VOLTUNE_SHARED_DATA) + path);
  RayCaster& caster = caster_with(vol, preset_or_fail(default_preset_for(path)));
  const FrameResult r = render_or_fail(caster, orbit(vol, 30, 20), whole_image(128, 128), {});
  CHECK(distinct_colours(r.image) > 200);
  CHECK(r.counters->non_empty > 1000);
  if (distinct_colours(r.image) <= 200) save_for_inspection(r.image, "scan");
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Bad requests fail with a message and leave the caster usable", "[display.raycaster]") {
  const Volume vol = load_or_fail("ml:16");
  RayCaster& caster = caster_with(vol, preset_or_fail("ml"));
  const Camera cam = orbit(vol, 0, 0);
  SECTION("parameters out of range") {
    RenderParams p;
    p.sample_dist = 0.0;
    auto r = caster.render(cam, whole_image(8, 8), p);
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains("sampleDist"));
    p = {};
    p.image_factor = 0.5;
    CHECK_FALSE(caster.render(cam, whole_image(8, 8), p).ok());
  }
  SECTION("a tile outside the wall") {
    auto r = caster.render(cam, {100, 100, {90, 0, 20, 10}}, {});
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains("does not fit"));
  }
  SECTION("a volume over the device's 3D-texture limit") {
    const std::uint32_t limit = gpu().device.info().max_image_dimension_3d;
    std::vector<std::uint8_t> voxels(limit + 1, 7);
    auto big = volume_from_source(voxels.data(), SourceType::UInt8, {limit + 1, 1, 1}, {1, 1, 1}, "too-long");
    REQUIRE(big.ok());
    auto s = caster.set_volume(*big);
    REQUIRE_FALSE(s.ok());
    CHECK_THAT(s.error().message, Catch::Contains("too-long") && Catch::Contains(std::to_string(limit)));
  }
  SECTION("no volume yet") {
    RayCaster fresh(gpu().device);
    auto r = fresh.render(cam, whole_image(8, 8), {});
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains("no volume"));
  }
  // Still renders afterwards.
  CHECK(caster.render(cam, whole_image(8, 8), {}).ok());
  REQUIRE_NO_VALIDATION_MESSAGES();
}
