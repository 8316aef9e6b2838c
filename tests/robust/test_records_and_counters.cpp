// Quality metrics through the metric record, timestamps, 64-bit counters and
// determinism (docs/robustness.md).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "common/image_quality.hpp"
#include "common/metric_record.hpp"
#include "common/wall_quality.hpp"
#include "display/counter_bounds.hpp"
#include "display/frame_record.hpp"
#include "common/gpu/timestamps.hpp"
#include "tests/robust/robust_util.hpp"

using namespace voltune;
using namespace voltune::test;
using namespace voltune::robust;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwo32 = 4294967296.0;

// A deterministic textured image (hash of the position), any size.
ImageRGBA8 pattern(std::uint32_t w, std::uint32_t h, std::uint32_t seed = 1) {
  ImageRGBA8 img(w, h);
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) {
      std::uint32_t v = (x * 73856093u) ^ (y * 19349663u) ^ (seed * 83492791u);
      v ^= v >> 13;
      v *= 0x5bd1e995u;
      v ^= v >> 15;
      std::uint8_t* p = img.at(x, y);
      p[0] = static_cast<std::uint8_t>((x * 255) / std::max(w, 1u) / 2 + (v & 63));
      p[1] = static_cast<std::uint8_t>((y * 255) / std::max(h, 1u) / 2 + ((v >> 8) & 63));
      p[2] = static_cast<std::uint8_t>((v >> 16) & 255);
      p[3] = 255;
    }
  return img;
}

ImageRGBA8 constant(std::uint32_t w, std::uint32_t h, std::uint8_t v) {
  ImageRGBA8 img(w, h);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = i % 4 == 3 ? 255 : v;
  return img;
}

ImageRGBA8 inverted(ImageRGBA8 img) {
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    if (i % 4 != 3) img.pixels[i] = static_cast<std::uint8_t>(255 - img.pixels[i]);
  return img;
}

// Every number in a JSON tree: none may be NaN (nlohmann writes NaN as null,
// so also: the quality fields must not be null once set).
bool has_nan(const nlohmann::json& j) {
  if (j.is_number_float()) return std::isnan(j.get<double>());
  if (j.is_object() || j.is_array()) {
    for (const auto& v : j) {
      if (has_nan(v)) return true;
    }
  }
  return false;
}

// The record path a frame's quality takes: compare_images -> set_quality ->
// to_json -> text -> metric_record_from_json.
MetricRecord through_record(const ImageRGBA8& test, const ImageRGBA8& reference, std::string& text) {
  const auto q = compare_images(test, reference);
  REQUIRE(q.ok());
  MetricRecord r;
  set_quality(r, *q);
  const nlohmann::json j = to_json(r);
  CHECK_FALSE(has_nan(j));
  CHECK_FALSE(j["psnr"].is_null());
  CHECK_FALSE(j["mssim"].is_null());
  CHECK_FALSE(j["ssim"].is_null());
  text = j.dump();
  auto back = metric_record_from_json(nlohmann::json::parse(text), "robust");
  REQUIRE(back.ok());
  REQUIRE(back->psnr.has_value());
  REQUIRE(back->mssim.has_value());
  REQUIRE(back->ssim.has_value());
  CHECK_FALSE(std::isnan(*back->psnr));
  CHECK(*back->mssim >= 0.0);
  CHECK(*back->mssim <= 1.0);
  CHECK(*back->ssim >= -1.0);
  CHECK(*back->ssim <= 1.0);
  CHECK(*back->psnr == q->psnr);  // exact through the text, +inf included
  CHECK(*back->mssim == q->msssim.mssim);
  return *back;
}

}  // namespace

TEST_CASE("Quality metrics at their extremes: exact values, never NaN in a record", "[robust]") {
  // The metric edge cases themselves are tested in tests/common
  // (test_image_quality.cpp, [common.quality][robust]); here each goes the
  // way a frame's quality goes into the record and back through JSON text.
  std::string text;
  SECTION("identical images: PSNR +inf (written \"inf\"), MS-SSIM 1") {
    for (const auto& [w, h] : {std::pair{256u, 256u}, std::pair{257u, 131u}, std::pair{15u, 12u},
                               std::pair{5u, 5u}, std::pair{1u, 1u}}) {
      INFO(w << "x" << h);
      const MetricRecord r = through_record(pattern(w, h), pattern(w, h), text);
      CHECK(*r.psnr == kInf);
      CHECK(text.find("\"psnr\":\"inf\"") != std::string::npos);
      CHECK(*r.mssim == Approx(1.0).epsilon(1e-12));
    }
  }
  SECTION("constant images, equal and different") {
    for (std::uint8_t v : {std::uint8_t{0}, std::uint8_t{128}, std::uint8_t{255}}) {
      const MetricRecord r = through_record(constant(64, 48, v), constant(64, 48, v), text);
      CHECK(*r.psnr == kInf);
      CHECK(*r.mssim == 1.0);
    }
    const MetricRecord r = through_record(constant(64, 48, 100), constant(64, 48, 140), text);
    CHECK(*r.psnr == Approx(10.0 * std::log10(255.0 * 255.0 / 1600.0)));
  }
  SECTION("black vs white: PSNR 0 exactly, MS-SSIM only the luminance term") {
    const MetricRecord r = through_record(constant(256, 256, 0), constant(256, 256, 255), text);
    CHECK(*r.psnr == 0.0);
    const double c1 = (0.01 * 255) * (0.01 * 255);
    CHECK(*r.mssim == Approx(std::pow(c1 / (255.0 * 255.0 + c1), 0.1333)).epsilon(1e-12));
  }
  SECTION("an image vs its inverse: negative structure clamps MS-SSIM to 0") {
    const ImageRGBA8 a = pattern(128, 96);
    const MetricRecord r = through_record(inverted(a), a, text);
    CHECK(*r.mssim == 0.0);
    CHECK(*r.ssim < 0.0);
    CHECK(std::isfinite(*r.psnr));
  }
  SECTION("smaller than the MS-SSIM pyramid and odd sizes") {
    for (const auto& [w, h] : {std::pair{40u, 40u}, std::pair{15u, 12u}, std::pair{10u, 200u},
                               std::pair{5u, 3u}, std::pair{1u, 1u}, std::pair{257u, 131u}, std::pair{11u, 11u}}) {
      INFO(w << "x" << h);
      const MetricRecord r = through_record(pattern(w, h, 2), pattern(w, h, 1), text);
      CHECK(r.mssim_scales == ssim_detail::scales_that_fit(w, h));
    }
    // A 1 x 1 black vs white pair: the global-statistics fallback, finite.
    const MetricRecord dot = through_record(constant(1, 1, 0), constant(1, 1, 255), text);
    CHECK(*dot.mssim_scales == 0);
  }
  SECTION("the wall's pooled figures: identical tiles, and no tiles at all") {
    TileQuality same{{0, 3000}, 1.0, 1000};
    const WallQuality w = combine_tile_quality({same, same});
    CHECK(w.psnr == kInf);
    CHECK(w.mssim == 1.0);
    const WallQuality none = combine_tile_quality({});
    CHECK(none.psnr == kInf);
    CHECK(none.mssim == 1.0);
  }
}

TEST_CASE("A GPU frame's record has no NaN, even with nothing to count", "[robust]") {
  // A view that misses the volume: rays = 0, so ert_percent would be 0 / 0.
  const Volume vol = load_or_fail("sphere:16");
  RayCaster& caster = caster_with(vol, preset_or_fail("grey"));
  const Camera away = look_at({0, -100, 0}, {0, -200, 0}, {0, 0, 1}, 30.0);
  for (const auto& view : {whole_image(1, 1), whole_image(37, 23)}) {
    const FrameResult f = render_or_fail(caster, away, view, {});
    REQUIRE(f.counters.has_value());
    CHECK(f.counters->rays == 0);
    RecordContext ctx;
    ctx.view = view;
    MetricRecord r = make_record(f, gpu().device.info(), ctx);
    set_quality(r, *compare_images(f.image, f.image));
    REQUIRE(r.ert_percent.has_value());
    CHECK(*r.ert_percent == 0.0);
    if (f.timings.time_ms) {
      // A near-zero-length kernel: a finite, non-negative time.
      CHECK(std::isfinite(*f.timings.time_ms));
      CHECK(*f.timings.time_ms >= 0.0);
      CHECK(*f.timings.time_ms < 1000.0);
      CHECK(f.timings.gpu_end_ticks >= f.timings.gpu_begin_ticks);
    }
    const nlohmann::json j = to_json(r);
    CHECK_FALSE(has_nan(j));
    CHECK(metric_record_from_json(nlohmann::json::parse(j.dump()), "frame").ok());
  }
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Timestamps: every valid-bit width wraps correctly and a zero-length interval is 0", "[robust]") {
  // The existing case ([display.device][robust]) covers 32, 36 and 64 bits;
  // here every width 1..64 with a wrap just past the top, garbage above the
  // valid bits, and the scale of the largest interval.
  for (std::uint32_t bits = 1; bits <= 64; ++bits) {
    const std::uint64_t mask = bits == 64 ? ~0ull : (1ull << bits) - 1;
    const std::uint64_t garbage = bits == 64 ? 0 : ~mask;
    INFO(bits << " valid bits");
    CHECK(vk::timestamp_ticks(7 | garbage, 7, bits) == 0);            // zero-length kernel
    CHECK(vk::timestamp_ticks(mask | garbage, 0, bits) == 1);          // wraps by one tick
    if (bits >= 4) CHECK(vk::timestamp_ticks(mask - 2, 5 | garbage, bits) == 8);
    CHECK(vk::timestamp_ticks(0, mask, bits) == mask);                 // the longest interval
  }
  const double longest = vk::ticks_to_ms(~0ull, 83.333f);
  CHECK(std::isfinite(longest));
  CHECK(longest == Approx(18446744073709551615.0 * 83.333 * 1e-6).epsilon(1e-6));
  CHECK(vk::ticks_to_ms(0, 1.0f) == 0.0);
}

TEST_CASE("Counters at 64-bit scale: the 44-megapixel wall at sampleDist 0.1 cannot overflow", "[robust]") {
  // The design (docs/metrics.md): 32-bit counts per lane, 32-bit subgroupAdd,
  // one 64-bit atomic per subgroup. Worst case for the reference wall
  // (configs/powerwall-5x1.json: 10800 x 4096 = 44.2 Mpx, five 2400 x 4096
  // tiles): the largest volume a side of 4096 voxels allows (isotropic, the
  // diagonal 7094 voxels), image factor 1 (every pixel a ray), the largest
  // subgroup Vulkan allows (128 lanes), backtracking doubling every sample.
  const glm::dvec3 extent{4096.0};
  const std::uint64_t wall_rays = 10800ull * 4096ull, tile_rays = 2400ull * 4096ull;
  const CounterBounds wall = counter_bounds(extent, 0.1, 128, wall_rays);
  const CounterBounds tile = counter_bounds(extent, 0.1, 128, tile_rays);
  INFO("segments per ray " << wall.segments_per_ray << ", per lane " << wall.per_lane << ", per subgroup "
                           << wall.per_subgroup << ", per tile " << tile.per_frame << ", per wall "
                           << wall.per_frame);
  CHECK(wall.segments_per_ray == 70946.0);      // ceil(7094.5 / 0.1) + 1
  CHECK(wall.per_lane == 141892.0);
  CHECK(wall.per_lane < kTwo32 / 128);           // 32-bit lanes: 30000 x headroom
  CHECK(wall.per_subgroup < kTwo32);             // 32-bit subgroup sums
  CHECK(tile.per_frame > kTwo32);                // a node's totals need 64 bits ...
  CHECK(wall.per_frame > 1000.0 * kTwo32);       // ... the wall's 1400 x more than 32 bits hold
  CHECK(wall.per_frame < 1e13);                  // 6.3e12: 2.9 million times below 2^64
  CHECK(wall.fits());
  // The smallest sampleDist (0.001) on the same volume still fits in 32-bit
  // lanes and subgroups; the 64-bit wall total has room for 10^4 such frames.
  const CounterBounds finest = counter_bounds(extent, 0.001, 128, wall_rays);
  CHECK(finest.per_subgroup < kTwo32);
  CHECK(finest.per_frame * 1e4 < 18446744073709551616.0);
  CHECK(finest.fits());
  // Only pathological spacing breaks the design, and the render refuses it.
  const CounterBounds stretched = counter_bounds({2.0, 2.0, 2e7}, 0.001, 32, 100);
  CHECK_FALSE(stretched.fits());
}

TEST_CASE("Counters: the 64-bit totals carry past 2^32 on the device, and impossible views are refused", "[robust]") {
  // Rendering 2^32 samples takes minutes on lavapipe, so the totals start at
  // just below 2^32 (RenderOptions::counter_start, for tests only): a cheap
  // frame must carry every counter past 2^32 exactly.
  const Volume vol = load_or_fail("ml:32");
  RayCaster& caster = caster_with(vol, preset_or_fail("ml"));
  const Camera cam = orbit(vol, 30, 20);
  const auto view = whole_image(64, 64);
  const FrameResult base = render_or_fail(caster, cam, view, {});
  const GpuCounters& b = *base.counters;
  REQUIRE(b.td > 0);
  REQUIRE(b.ert_rays > 0);
  for (const std::uint64_t start : {(1ull << 32) - 100, (1ull << 40) + (1ull << 32) - 1, (1ull << 63) - 1000}) {
    RenderOptions o;
    o.counter_start = start;
    const FrameResult r = render_or_fail(caster, cam, view, {}, o);
    const GpuCounters& c = *r.counters;
    INFO("start " << start);
    CHECK(c.rays == start + b.rays);
    CHECK(c.samples == start + b.samples);
    CHECK(c.non_empty == start + b.non_empty);
    CHECK(c.ert_rays == start + b.ert_rays);
    CHECK(c.td == start + b.td);
    CHECK(c.iterations == start + b.iterations);
    CHECK(r.image == base.image);
  }
  // A stretched volume whose rays would need more segments than float32
  // indexes exactly (2^24) is refused before anything is dispatched.
  Volume stretched = load_or_fail("ml:8");
  stretched.spacing = {1.0, 1.0, 1e7};
  RayCaster& s = caster_with(stretched, preset_or_fail("ml"));
  RenderParams fine;
  fine.sample_dist = 0.001;
  auto refused = s.render(orbit(stretched, 30, 20), whole_image(8, 8), fine);
  REQUIRE_FALSE(refused.ok());
  CHECK_THAT(refused.error().message, Catch::Contains("2^24") && Catch::Contains("sampleDist"));
  REQUIRE_NO_VALIDATION_MESSAGES();
}

TEST_CASE("Determinism: the same frame twice is bit-identical on the same device", "[robust]") {
  // Image and every counter (td and iterations too: the subgroup layout is
  // fixed), with another frame rendered between the two, all optimisations
  // on, a non-integer image factor and a tile.
  const std::string spec = GENERATE(as<std::string>{}, "ml:48", "jet:96x48x48");
  const Volume vol = load_or_fail(spec);
  const TransferFunction tf = preset_or_fail(default_preset_for(spec));
  RayCaster& caster = caster_with(vol, tf);
  RenderParams p;
  p.image_factor = 2.5;
  const TileView view{160, 120, {17, 9, 120, 100}};
  const Camera cam = orbit(vol, 30, 20);
  const FrameResult a = render_or_fail(caster, cam, view, p);
  const FrameResult other = render_or_fail(caster, orbit(vol, 100, -40), whole_image(64, 64), {});
  const FrameResult b = render_or_fail(caster, cam, view, p);
  CHECK(a.image == b.image);
  CHECK(std::memcmp(&*a.counters, &*b.counters, sizeof(GpuCounters)) == 0);
  CHECK(distinct_colours(a.image) > 100);
  CHECK(other.counters->rays > 0);
  REQUIRE_NO_VALIDATION_MESSAGES();
}
