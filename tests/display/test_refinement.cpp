// Refinement at rest (issue 15.3): passes of the reference params on pixel
// lattices, accumulated into the tile the node showed last, end exactly on
// the reference image; each pass changes its lattice's pixels and no other.
#include <set>

#include "common/camera.hpp"
#include "common/refinement.hpp"
#include "tests/display/gpu_fixture.hpp"

using namespace voltune;
using namespace voltune::test;

namespace {

bool on_tile_lattice(const TileView& view, std::uint32_t x, std::uint32_t y, std::uint32_t stride, LatticeOffset o) {
  return on_lattice(view.tile.x + x, stride, o.x) && on_lattice(view.tile.y + y, stride, o.y);
}

}  // namespace

TEST_CASE("Refinement passes end on the reference image exactly", "[display.refine]") {
  const std::string spec = GENERATE(as<std::string>{}, "jet:96x48x48", "ml:64");
  const std::uint32_t stride = GENERATE(2u, 3u, 5u);
  const Volume vol = load_or_fail(spec);
  RayCaster& caster = caster_with(vol, preset_or_fail(default_preset_for(spec)));
  const Camera cam = orbit_camera(centred_box(vol.extent()), 35, 20, 0.9);
  // An interior tile of a wall (the lattice is in wall pixels), with blend ramps.
  TileView view;
  view.wall_width = 181;
  view.wall_height = 97;
  view.tile = {37, 11, 101, 77};
  RenderOptions controlled;
  controlled.seed_refinement = true;
  controlled.blend = {6, 5, 0, 4};
  RenderParams coarse;  // what the controller chose while moving
  coarse.sample_dist = 2.0;
  coarse.image_factor = 2.0;
  const RenderParams reference = reference_params(coarse);
  REQUIRE(reference.image_factor == 1.0);
  RenderOptions plain;
  plain.blend = controlled.blend;
  const FrameResult ref = render_or_fail(caster, cam, view, reference, plain);
  const ImageRGBA8 ref_shown = caster.read_shown_image();

  const FrameResult seed = render_or_fail(caster, cam, view, coarse, controlled);
  REQUIRE(compare(seed.image, ref.image).max_abs > 0);  // something to refine
  // A reference render in between (the daemon's reference capture) must not
  // disturb the accumulation.
  (void)render_or_fail(caster, cam, view, reference, plain);
  REQUIRE(caster.has_refinement_seed(cam, view));

  ImageRGBA8 before = seed.image;
  std::set<std::pair<std::uint32_t, std::uint32_t>> offsets;
  for (std::uint32_t pass = 0; pass < stride * stride; ++pass) {
    RenderOptions o = plain;
    o.interleave = RenderOptions::Interleave{stride, refine_offset(stride, pass)};
    const LatticeOffset off = o.interleave->offset;
    offsets.insert({off.x, off.y});
    const FrameResult r = render_or_fail(caster, cam, view, reference, o);
    INFO(spec << " stride " << stride << " pass " << pass << " offset " << off.x << "," << off.y);
    // The pass cast the lattice's rays only: one per lattice pixel of the tile.
    std::size_t lattice_pixels = 0;
    for (std::uint32_t y = 0; y < view.tile.height; ++y) {
      for (std::uint32_t x = 0; x < view.tile.width; ++x) lattice_pixels += on_tile_lattice(view, x, y, stride, off);
    }
    CHECK(std::size_t{r.grid.width} * r.grid.height == lattice_pixels);
    REQUIRE(r.counters.has_value());
    CHECK(r.counters->rays <= lattice_pixels);
    std::size_t wrong_lattice = 0, changed_elsewhere = 0;
    for (std::uint32_t y = 0; y < view.tile.height; ++y) {
      for (std::uint32_t x = 0; x < view.tile.width; ++x) {
        const std::size_t i = (std::size_t{y} * view.tile.width + x) * 4;
        for (int c = 0; c < 3; ++c) {
          if (on_tile_lattice(view, x, y, stride, off)) {
            wrong_lattice += r.image.pixels[i + c] != ref.image.pixels[i + c];
          } else {
            changed_elsewhere += r.image.pixels[i + c] != before.pixels[i + c];
          }
        }
      }
    }
    CHECK(wrong_lattice == 0);
    CHECK(changed_elsewhere == 0);
    before = r.image;
  }
  CHECK(offsets.size() == stride * stride);  // every lattice once
  const ImageDiff d = compare(before, ref.image);
  INFO("after all passes: max diff " << d.max_abs << ", " << d.differing_pixels << " pixels differ");
  CHECK(d.max_abs == 0);
  // The shown (edge-blended) tile is the reference's too, within the one
  // rounding of the accumulation's 8 bits before the ramp.
  CHECK(compare(caster.read_shown_image(), ref_shown).max_abs <= 1);
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("A refinement pass needs a seed of the same view and scene", "[display.refine]") {
  const Volume vol = load_or_fail("ml:64");
  RayCaster& caster = caster_with(vol, preset_or_fail(default_preset_for("ml:64")));
  const Box box = centred_box(vol.extent());
  const Camera cam = orbit_camera(box, 30, 20);
  const TileView view = whole_image(64, 48);
  RenderOptions pass;
  pass.interleave = RenderOptions::Interleave{2, refine_offset(2, 1)};
  RenderParams ref;
  ref.sample_dist = 0.5;
  // A caster that has rendered nothing with a seed has nothing to refine.
  RenderOptions seeded;
  seeded.seed_refinement = true;
  (void)render_or_fail(caster, cam, view, RenderParams{}, seeded);
  CHECK(caster.render(cam, view, ref, pass).ok());
  // Another camera, another tile, a new transfer function: no seed.
  CHECK_FALSE(caster.has_refinement_seed(orbit_camera(box, 31, 20), view));
  CHECK_FALSE(caster.has_refinement_seed(cam, whole_image(64, 47)));
  auto r = caster.render(orbit_camera(box, 31, 20), view, ref, pass);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.find("seeded frame") != std::string::npos);
  caster.set_transfer_function(preset_or_fail("grey"));
  CHECK_FALSE(caster.has_refinement_seed(cam, view));
  // Bad passes are refused with what was wrong.
  (void)render_or_fail(caster, cam, view, RenderParams{}, seeded);
  RenderOptions bad = pass;
  bad.interleave->offset = {2, 0};
  auto b = caster.render(cam, view, ref, bad);
  REQUIRE_FALSE(b.ok());
  CHECK(b.error().message.find("offset 2,0 of stride 2") != std::string::npos);
  RenderParams factor = ref;
  factor.image_factor = 2.0;
  auto f = caster.render(cam, view, factor, pass);
  REQUIRE_FALSE(f.ok());
  CHECK(f.error().message.find("imageFactor 1") != std::string::npos);
  REQUIRE_NO_VALIDATION_MESSAGES();
}
