#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "common/camera.hpp"
#include "display/background_reference.hpp"
#include "display/reference.hpp"
#include "tests/display/gpu_fixture.hpp"

using namespace voltune;
using namespace voltune::test;

TEST_CASE("A background reference rendered band by band equals the reference rendered at once", "[display.reference]") {
  const Volume vol = load_or_fail("ml:48");
  const TransferFunction tf = preset_or_fail("ml");
  RayCaster& caster = caster_with(vol, tf);
  const Camera cam = orbit_camera(centred_box(vol.extent()), 30, 20);
  // A tile of a wall, not at its top: bands are placed in wall coordinates.
  const TileView view{160, 120, {40, 30, 90, 70}};
  RenderParams params;
  params.sample_dist = 0.5;

  ReferenceCache whole_cache;
  const auto whole = whole_cache.get(caster, tf, cam, view, params);
  REQUIRE(whole.ok());
  CHECK(whole->tf == tf_fingerprint_hex(tf));

  const std::string key = ReferenceCache::key_of(caster, tf, cam, view, params);
  BackgroundReference background(key, tf_fingerprint_hex(tf), cam, view, params);
  // A tiny target: after the first band every band is a row or a few.
  const double target_ms = GENERATE(0.001, 1000.0);
  while (!background.done()) REQUIRE(background.render_band(caster, target_ms).ok());
  if (target_ms < 1.0) CHECK(background.bands() > 10);
  else CHECK(background.bands() <= 2);  // 8 rows, then the rest at once
  CHECK(background.fraction_done() == 1.0);
  const Reference bands = std::move(background).finish();
  const ImageDiff diff = compare(bands.image, whole->image);
  CHECK(diff.max_abs == 0);
  CHECK(bands.key == whole->key);
  CHECK(bands.tf == whole->tf);
  CHECK(bands.render_ms > 0.0);
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("A reference put in the cache is found with its TF, in memory and on disk", "[display.reference]") {
  const Volume vol = load_or_fail("ml:32");
  const TransferFunction tf = preset_or_fail("ml");
  RayCaster& caster = caster_with(vol, tf);
  const Camera cam = orbit_camera(centred_box(vol.extent()), 10, 10);
  const TileView view = whole_image(40, 30);
  RenderParams params;
  const std::string key = ReferenceCache::key_of(caster, tf, cam, view, params);
  BackgroundReference background(key, tf_fingerprint_hex(tf), cam, view, params);
  while (!background.done()) REQUIRE(background.render_band(caster, 1.0).ok());
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "voltune-test-background-reference";
  std::filesystem::remove_all(dir);
  {
    ReferenceCache cache(dir.string());
    CHECK_FALSE(cache.find(key, view).has_value());
    cache.put(std::move(background).finish());
    const auto found = cache.find(key, view);
    REQUIRE(found.has_value());
    CHECK(found->tf == tf_fingerprint_hex(tf));
    CHECK(found->from_cache);
  }
  ReferenceCache from_disk(dir.string());
  const auto found = from_disk.find(key, view);
  REQUIRE(found.has_value());
  CHECK(found->tf == tf_fingerprint_hex(tf));
  // An entry written before the TF field is rendered again, not trusted.
  std::ofstream(dir / (key + ".json")) << R"({"render_ms": 5.0, "key": ")" << key << "\"}\n";
  CHECK_FALSE(ReferenceCache(dir.string()).find(key, view).has_value());
  std::filesystem::remove_all(dir);
  REQUIRE_NO_VALIDATION_MESSAGES();
}
