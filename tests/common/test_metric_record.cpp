#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <set>

#include "common/metric_record.hpp"

using namespace voltune;
using nlohmann::json;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kMaxU64 = std::numeric_limits<std::uint64_t>::max();
constexpr std::uint64_t kTwo53Plus1 = (std::uint64_t{1} << 53) + 1;

// Every field set to a value different from its default.
MetricRecord full_record() {
  MetricRecord r;
  r.node = "node-3";
  r.frame_id = 41;
  r.start_ns = 1'000'000'123;
  r.end_ns = 1'016'000'456;
  r.gpu_start_ns = 1'001'000'000;
  r.gpu_end_ns = -7;  // signed on purpose
  r.device = "NVIDIA H100";
  r.subgroup_size = 32;
  r.variant = "shading+ert+ess+adaptive+counters";
  r.variant_notes = {"ess off: tiny volume", "adaptive off, with ess"};
  r.volume = "jet:256";
  r.transfer_function = "bone";
  r.camera.eye = {0.1, -2.5, 0.3333333333333333};
  r.camera.forward = {0.0, 1.0, 0.0};
  r.camera.up = {0.0, 0.0, 1.0};
  r.camera.fovy_deg = 42.5;
  r.view.wall_width = 7680;
  r.view.wall_height = 4320;
  r.view.tile = {1920, 1080, 1920, 1080};
  r.lowres = {3840, 2160, 959, 539, 962, 542};
  r.params.sample_dist = 0.25;
  r.params.image_factor = 2.0;
  r.params.ert = false;
  r.params.ert_threshold = 0.95;
  r.params.ess = false;
  r.params.ess_factor = 8;
  r.params.adaptive = false;
  r.params.shading = false;
  r.params.background = {0.1, 0.2, 0.3};
  r.params.lighting = {0.2, 0.6, 0.4, 16.0};
  r.time_ms = 12.125;
  r.upscale_ms = 0.5;
  r.frame_ms = 16.7;
  r.breakdown = {0.01, 14.0, 1.5, 2.25, 0.125, 0.0625};
  r.util = 97.5;
  r.util_source = "nvml";
  r.rays = kTwo53Plus1;
  r.samples = kMaxU64;
  r.non_empty = 123456789012345;
  r.ert_rays = 5;
  r.ert_percent = 12.5;
  r.td = 77;
  r.iterations = 1'000'000'000'000;
  r.psnr = 41.0625;
  r.mssim = 0.9875;
  r.ssim = 0.975;
  r.mssim_scales = 4;
  r.reference = "ref:abc123";
  r.reference_ms = 950.0;
  r.frames = 10;
  r.frame_ms_min = 15.0;
  r.frame_ms_max = 18.5;
  r.time_ms_min = 11.0;
  r.time_ms_max = 13.75;
  r.predicted_ms = 11.5;
  r.refine_pass = 3;
  r.refine_passes = 16;
  r.tf_fingerprint = "00ff00ff00ff00ff";
  r.reference_tf = "00ff00ff00ff00ff";
  return r;
}

// As a reader sees it: through the text of a JSON line.
Result<MetricRecord> through_text(const MetricRecord& r) {
  return metric_record_from_json(json::parse(to_json(r).dump()), "test");
}

void check_same(const glm::dvec3& a, const glm::dvec3& b) {
  CHECK(a.x == b.x);
  CHECK(a.y == b.y);
  CHECK(a.z == b.z);
}

void check_same(const MetricRecord& a, const MetricRecord& b) {
  CHECK(a.record_version == b.record_version);
  CHECK(a.node == b.node);
  CHECK(a.frame_id == b.frame_id);
  CHECK(a.start_ns == b.start_ns);
  CHECK(a.end_ns == b.end_ns);
  CHECK(a.gpu_start_ns == b.gpu_start_ns);
  CHECK(a.gpu_end_ns == b.gpu_end_ns);
  CHECK(a.device == b.device);
  CHECK(a.subgroup_size == b.subgroup_size);
  CHECK(a.variant == b.variant);
  CHECK(a.variant_notes == b.variant_notes);
  CHECK(a.volume == b.volume);
  CHECK(a.transfer_function == b.transfer_function);
  check_same(a.camera.eye, b.camera.eye);
  check_same(a.camera.forward, b.camera.forward);
  check_same(a.camera.up, b.camera.up);
  CHECK(a.camera.fovy_deg == b.camera.fovy_deg);
  CHECK(a.view.wall_width == b.view.wall_width);
  CHECK(a.view.wall_height == b.view.wall_height);
  CHECK(a.view.tile == b.view.tile);
  CHECK(a.lowres.grid_width == b.lowres.grid_width);
  CHECK(a.lowres.grid_height == b.lowres.grid_height);
  CHECK(a.lowres.origin_x == b.lowres.origin_x);
  CHECK(a.lowres.origin_y == b.lowres.origin_y);
  CHECK(a.lowres.width == b.lowres.width);
  CHECK(a.lowres.height == b.lowres.height);
  CHECK(a.params.sample_dist == b.params.sample_dist);
  CHECK(a.params.image_factor == b.params.image_factor);
  CHECK(a.params.ert == b.params.ert);
  CHECK(a.params.ert_threshold == b.params.ert_threshold);
  CHECK(a.params.ess == b.params.ess);
  CHECK(a.params.ess_factor == b.params.ess_factor);
  CHECK(a.params.adaptive == b.params.adaptive);
  CHECK(a.params.shading == b.params.shading);
  check_same(a.params.background, b.params.background);
  CHECK(a.params.lighting.ambient == b.params.lighting.ambient);
  CHECK(a.params.lighting.diffuse == b.params.lighting.diffuse);
  CHECK(a.params.lighting.specular == b.params.lighting.specular);
  CHECK(a.params.lighting.shininess == b.params.lighting.shininess);
  CHECK(a.time_ms == b.time_ms);
  CHECK(a.upscale_ms == b.upscale_ms);
  CHECK(a.frame_ms == b.frame_ms);
  CHECK(a.breakdown.upload_ms == b.breakdown.upload_ms);
  CHECK(a.breakdown.gpu_ms == b.breakdown.gpu_ms);
  CHECK(a.breakdown.readback_ms == b.breakdown.readback_ms);
  CHECK(a.breakdown.quality_ms == b.breakdown.quality_ms);
  CHECK(a.breakdown.blend_ms == b.breakdown.blend_ms);
  CHECK(a.breakdown.present_ms == b.breakdown.present_ms);
  CHECK(a.util == b.util);
  CHECK(a.util_source == b.util_source);
  CHECK(a.rays == b.rays);
  CHECK(a.samples == b.samples);
  CHECK(a.non_empty == b.non_empty);
  CHECK(a.ert_rays == b.ert_rays);
  CHECK(a.ert_percent == b.ert_percent);
  CHECK(a.td == b.td);
  CHECK(a.iterations == b.iterations);
  CHECK(a.psnr == b.psnr);
  CHECK(a.mssim == b.mssim);
  CHECK(a.ssim == b.ssim);
  CHECK(a.mssim_scales == b.mssim_scales);
  CHECK(a.reference == b.reference);
  CHECK(a.reference_ms == b.reference_ms);
  CHECK(a.frames == b.frames);
  CHECK(a.frame_ms_min == b.frame_ms_min);
  CHECK(a.frame_ms_max == b.frame_ms_max);
  CHECK(a.time_ms_min == b.time_ms_min);
  CHECK(a.time_ms_max == b.time_ms_max);
  CHECK(a.predicted_ms == b.predicted_ms);
  CHECK(a.refine_pass == b.refine_pass);
  CHECK(a.refine_passes == b.refine_passes);
  CHECK(a.tf_fingerprint == b.tf_fingerprint);
  CHECK(a.reference_tf == b.reference_tf);
  CHECK(a.reference_pending == b.reference_pending);
}

// The error message of reading `j`, or "" when it reads.
std::string error_of(const json& j) {
  auto r = metric_record_from_json(j, "src:1");
  return r.ok() ? std::string() : r.error().message;
}

// The JSON of a record with one value replaced.
json with(json j, const json::json_pointer& where, json value) {
  j[where] = std::move(value);
  return j;
}
json with(const MetricRecord& r, const json::json_pointer& where, json value) {
  return with(to_json(r), where, std::move(value));
}

}  // namespace

TEST_CASE("A fully populated metric record survives JSON text", "[common.record]") {
  const MetricRecord r = full_record();
  const auto back = through_text(r);
  REQUIRE(back.ok());
  check_same(*back, r);
  CHECK(to_json(*back) == to_json(r));
}

TEST_CASE("A minimal metric record writes nulls and reads them as absent", "[common.record]") {
  const MetricRecord r;  // every optional absent
  const json j = to_json(r);
  for (const char* key : {"gpu_start_ns", "gpu_end_ns", "time_ms", "upscale_ms", "util", "rays", "samples",
                          "non_empty", "ert_rays", "ert_percent", "td", "iterations", "psnr", "mssim", "ssim",
                          "mssim_scales", "reference_ms", "frame_ms_min", "frame_ms_max", "time_ms_min",
                          "time_ms_max", "predicted_ms", "refine_pass", "refine_passes"}) {
    INFO(key);
    REQUIRE(j.contains(key));
    CHECK(j[key].is_null());
  }
  const auto back = through_text(r);
  REQUIRE(back.ok());
  check_same(*back, r);
}

TEST_CASE("The metric record JSON has exactly the documented keys", "[common.record]") {
  const std::set<std::string> expected = {
      "record_version", "node", "frame_id", "start_ns", "end_ns", "gpu_start_ns", "gpu_end_ns", "clock",
      "device", "subgroup_size", "variant", "variant_notes", "volume", "transfer_function", "camera", "wall",
      "tile", "lowres", "params", "time_ms", "upscale_ms", "frame_ms", "breakdown", "util", "util_source",
      "rays", "samples", "non_empty", "ert_rays", "ert_percent", "td", "iterations", "psnr", "mssim", "ssim",
      "mssim_scales", "reference", "reference_ms", "frames", "frame_ms_min", "frame_ms_max", "time_ms_min",
      "time_ms_max", "predicted_ms", "refine_pass", "refine_passes", "tf_fingerprint", "reference_tf",
      "reference_pending"};
  const json j = to_json(full_record());
  std::set<std::string> keys;
  for (const auto& item : j.items()) keys.insert(item.key());
  CHECK(keys == expected);
  CHECK(j["clock"] == "CLOCK_MONOTONIC");
  CHECK(j["wall"] == json({7680, 4320}));
  CHECK(j["tile"] == json({1920, 1080, 1920, 1080}));
  CHECK(j["lowres"] == json({{"grid", {3840, 2160}}, {"origin", {959, 539}}, {"size", {962, 542}}}));
  CHECK(j["camera"] == full_record().camera.to_json());
  CHECK(j["params"] == full_record().params.to_json());
  CHECK(j["breakdown"].size() == 6);
}

TEST_CASE("predicted_ms: absent in older records reads as null, and is checked on the wire", "[common.record]") {
  json j = to_json(full_record());
  REQUIRE(j["predicted_ms"] == 11.5);
  j.erase("predicted_ms");  // a record written before the field existed
  const auto old = metric_record_from_json(j, "src:1");
  REQUIRE(old.ok());
  CHECK_FALSE(old->predicted_ms.has_value());
  CHECK(to_json(*old)["predicted_ms"].is_null());
  CHECK(error_of(with(full_record(), json::json_pointer("/predicted_ms"), "fast")).find("predicted_ms") !=
        std::string::npos);
  MetricRecord wire;
  wire.frame_id = 1;
  wire.view = {240, 410, {0, 0, 240, 410}};
  wire.lowres = low_res_grid(wire.view, 1.0);
  wire.predicted_ms = 20.0;
  CHECK(check_wire_ranges(wire).ok());
  wire.predicted_ms = -1.0;
  const auto s = check_wire_ranges(wire);
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().message.find("predicted_ms") != std::string::npos);
}

TEST_CASE("Records of interior tiles of a grid wall pass the wire ranges at every image factor", "[common.record]") {
  // A 3 x 3 wall of 240 x 200 tiles: the middle one has neighbours on all
  // four sides, so its low-resolution grid keeps every margin sample.
  for (const double f : {1.0, 1.5, 2.0, 4.0}) {
    MetricRecord r;
    r.frame_id = 1;
    r.view = {720, 600, {240, 200, 240, 200}};
    r.lowres = low_res_grid(r.view, f);
    INFO("imageFactor " << f << ": grid " << r.lowres.width << "x" << r.lowres.height);
    CHECK(check_wire_ranges(r).ok());
  }
  MetricRecord too_many;
  too_many.frame_id = 1;
  too_many.view = {720, 600, {240, 200, 240, 200}};
  too_many.lowres = low_res_grid(too_many.view, 1.0);
  too_many.lowres.width += 4;
  CHECK_FALSE(check_wire_ranges(too_many).ok());
}

TEST_CASE("64-bit counters round-trip exactly", "[common.record]") {
  MetricRecord r;
  r.samples = kMaxU64;
  r.rays = kTwo53Plus1;
  r.iterations = 0;
  const std::string text = to_json(r).dump();
  CHECK(text.find("\"samples\":18446744073709551615") != std::string::npos);
  CHECK(text.find("\"rays\":9007199254740993") != std::string::npos);
  const auto back = through_text(r);
  REQUIRE(back.ok());
  CHECK(back->samples == kMaxU64);
  CHECK(back->rays == kTwo53Plus1);
  CHECK(back->iterations == std::uint64_t{0});
}

TEST_CASE("Infinities are strings and NaN becomes null", "[common.record]") {
  CHECK(number_or_inf(kInf) == "inf");
  CHECK(number_or_inf(-kInf) == "-inf");
  CHECK(number_or_inf(std::nan("")).is_null());
  CHECK(number_or_inf(2.5) == 2.5);

  MetricRecord r;
  r.psnr = kInf;
  r.ssim = -kInf;
  r.util = std::nan("");
  r.util_source = "cpu";
  r.frame_ms = std::nan("");  // not optional: null reads back as NaN
  const json j = to_json(r);
  CHECK(j["psnr"] == "inf");
  CHECK(j["ssim"] == "-inf");
  CHECK(j["util"].is_null());
  CHECK(j["frame_ms"].is_null());
  CHECK(j.dump().find("NaN") == std::string::npos);
  const auto back = through_text(r);
  REQUIRE(back.ok());
  CHECK(back->psnr == kInf);
  CHECK(back->ssim == -kInf);
  CHECK_FALSE(back->util.has_value());
  CHECK(std::isnan(back->frame_ms));
}

TEST_CASE("number_or_inf_from_json accepts numbers and our infinity strings only", "[common.record]") {
  CHECK(*number_or_inf_from_json(json(3), "x") == 3.0);
  CHECK(*number_or_inf_from_json(json(-0.125), "x") == -0.125);
  CHECK(*number_or_inf_from_json(json(kMaxU64), "x") == 18446744073709551615.0);
  CHECK(*number_or_inf_from_json(json("inf"), "x") == kInf);
  CHECK(*number_or_inf_from_json(json("-inf"), "x") == -kInf);
  for (const json& bad : {json("Infinity"), json("-Infinity"), json("nan"), json("1.5"), json(nullptr),
                          json(true), json::array({1})}) {
    INFO(bad.dump());
    const auto r = number_or_inf_from_json(bad, "what");
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().message.rfind("what: ", 0) == 0);
  }
}

TEST_CASE("Reading a metric record is strict and names the field", "[common.record]") {
  const MetricRecord r = full_record();
  using P = json::json_pointer;

  SECTION("missing fields") {
    for (const char* key : {"samples", "node", "clock", "psnr", "breakdown", "reference", "time_ms_max"}) {
      INFO(key);
      json j = to_json(r);
      j.erase(key);
      CHECK(error_of(j) == std::string("src:1: ") + key + ": missing");
    }
    json j = to_json(r);
    j["params"]["lighting"].erase("shininess");
    CHECK(error_of(j) == "src:1: params.lighting.shininess: missing");
  }
  SECTION("wrong types") {
    // One reader for every JSON input of the project (strict_json.hpp): "source: field.path: what".
    CHECK(error_of(with(r, P("/samples"), "12")) == "src:1: samples: must be a non-negative integer, got \"12\"");
    CHECK(error_of(with(r, P("/samples"), -1)) == "src:1: samples: must be a non-negative integer, got -1");
    CHECK(error_of(with(r, P("/samples"), 1.5)) == "src:1: samples: must be a non-negative integer, got 1.5");
    CHECK(error_of(with(r, P("/frame_id"), nullptr)) == "src:1: frame_id: must be a non-negative integer, got null");
    CHECK(error_of(with(r, P("/subgroup_size"), std::uint64_t{1} << 32)) ==
          "src:1: subgroup_size: 4294967296 is out of range [0, 4294967295]");
    CHECK(error_of(with(r, P("/start_ns"), kMaxU64)) == "src:1: start_ns: must be an integer, got 18446744073709551615");
    CHECK(error_of(with(r, P("/node"), 3)) == "src:1: node: must be a string, got 3");
    CHECK(error_of(with(r, P("/psnr"), "Infinity")) ==
          "src:1: psnr: must be a number, \"inf\", \"-inf\" or null, got \"Infinity\"");
    CHECK(error_of(with(r, P("/variant_notes"), json::array({"a", 1}))) == "src:1: variant_notes[1]: must be a string");
    CHECK(error_of(with(r, P("/params/ert"), 1)) == "src:1: params.ert: must be true or false, got 1");
    CHECK(error_of(with(r, P("/params/lighting/ambient"), "x")).find("params.lighting.ambient: ") != std::string::npos);
    CHECK(error_of(with(r, P("/params/essFactor"), -6)).find("params.essFactor: ") != std::string::npos);
    CHECK(error_of(with(r, P("/camera/eye"), json::array({1, 2}))) == "src:1: camera.eye: must be an array of 3 numbers");
    CHECK(error_of(with(r, P("/camera"), json::array())) == "src:1: camera: must be a JSON object, got []");
    CHECK(error_of(with(r, P("/wall"), json::array({1, 2, 3}))) ==
          "src:1: wall: must be an array of 2 unsigned 32-bit integers");
    CHECK(error_of(with(r, P("/tile/1"), -1)).find("tile[1]: ") != std::string::npos);
    CHECK(error_of(with(r, P("/lowres/origin"), "0,0")).find("lowres.origin: ") != std::string::npos);
    CHECK(error_of(with(r, P("/mssim_scales"), 5.0)).find("mssim_scales: ") != std::string::npos);
    CHECK(error_of(with(r, P("/clock"), "CLOCK_REALTIME")).find("clock: ") != std::string::npos);
    CHECK(error_of(json::array()) == "src:1: a metric record must be a JSON object");
  }
  SECTION("versions") {
    CHECK(error_of(with(r, P("/record_version"), 2)) == "src:1: record_version 2 is newer than this reader (1)");
    CHECK(error_of(with(r, P("/record_version"), "1")) == "src:1: field 'record_version' must be an integer");
    CHECK(error_of(with(r, P("/record_version"), 1.0)) == "src:1: field 'record_version' must be an integer");
    CHECK_FALSE(error_of(with(r, P("/record_version"), 0)).empty());
    json j = to_json(r);
    j.erase("record_version");
    CHECK(error_of(j) == "src:1: missing field 'record_version'");
    // A newer record is refused for its version, not for the fields it lacks.
    CHECK(error_of(json{{"record_version", 7}}) == "src:1: record_version 7 is newer than this reader (1)");
  }
  SECTION("util_source") {
    CHECK(error_of(with(r, P("/util_source"), "gpu")).find("'util_source'") != std::string::npos);
    CHECK(error_of(with(r, P("/util_source"), "none")).find("'util_source'") != std::string::npos);
    CHECK(error_of(with(with(r, P("/util"), nullptr), P("/util_source"), "none")).empty());
    CHECK(error_of(with(r, P("/util_source"), "cpu")).empty());
  }
  SECTION("unknown keys are ignored") {
    json j = to_json(r);
    j["added_in_1_1"] = {{"anything", 1}};
    j["params"]["newKnob"] = true;
    const auto back = metric_record_from_json(j, "src:1");
    REQUIRE(back.ok());
    check_same(*back, r);
  }
}

TEST_CASE("The lever parameters round-trip, and records from before them read as the defaults", "[common.record]") {
  MetricRecord r = full_record();
  r.params.ess_grid = false;
  r.params.gradients = GradientSource::Central;
  const auto back = through_text(r);
  REQUIRE(back.ok());
  CHECK_FALSE(back->params.ess_grid);
  CHECK(back->params.gradients == GradientSource::Central);
  json old = to_json(r);
  old["params"].erase("essGrid");
  old["params"].erase("gradients");
  const auto o = metric_record_from_json(old, "old.jsonl:1");
  REQUIRE(o.ok());
  CHECK(o->params.ess_grid);
  CHECK(o->params.gradients == GradientSource::Auto);
  old["params"]["gradients"] = "sobel";
  const auto bad = metric_record_from_json(old, "old.jsonl:1");
  REQUIRE_FALSE(bad.ok());
  CHECK_THAT(bad.error().message, Catch::Contains("params.gradients"));
}

TEST_CASE("refine_pass and refine_passes: both or neither, the pass below the count", "[common.record]") {
  json j = to_json(full_record());
  j.erase("refine_pass");
  j.erase("refine_passes");  // a record written before the fields existed
  const auto old = metric_record_from_json(j, "src:1");
  REQUIRE(old.ok());
  CHECK_FALSE(old->refine_pass.has_value());
  CHECK(error_of(with(full_record(), json::json_pointer("/refine_pass"), 16)).find("refine_pass") != std::string::npos);
  CHECK(error_of(with(full_record(), json::json_pointer("/refine_passes"), nullptr)).find("refine_pass") !=
        std::string::npos);
  MetricRecord wire;
  wire.frame_id = 1;
  wire.view = {240, 410, {0, 0, 240, 410}};
  wire.lowres = low_res_grid(wire.view, 1.0);
  wire.refine_pass = 63;
  wire.refine_passes = 64;
  CHECK(check_wire_ranges(wire).ok());
  wire.refine_passes = 81;
  wire.refine_pass = 3;
  const auto s = check_wire_ranges(wire);
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().message.find("refine_passes <= 64") != std::string::npos);
}

TEST_CASE("The reference TF fields: absent in older records, and quality only against the frame's own TF", "[common.record]") {
  json j = to_json(full_record());
  for (const char* key : {"tf_fingerprint", "reference_tf", "reference_pending"}) j.erase(key);  // an older record
  const auto old = metric_record_from_json(j, "src:1");
  REQUIRE(old.ok());
  CHECK(old->tf_fingerprint.empty());
  CHECK(old->reference_tf.empty());
  CHECK_FALSE(old->reference_pending);
  CHECK(error_of(with(full_record(), json::json_pointer("/reference_pending"), "yes")).find("reference_pending") !=
        std::string::npos);

  MetricRecord wire;
  wire.frame_id = 1;
  wire.view = {240, 410, {0, 0, 240, 410}};
  wire.lowres = low_res_grid(wire.view, 1.0);
  wire.tf_fingerprint = "0123456789abcdef";
  wire.reference_pending = true;  // no quality yet
  CHECK(check_wire_ranges(wire).ok());
  wire.reference_pending = false;
  wire.psnr = 30.0;
  wire.reference_tf = wire.tf_fingerprint;
  CHECK(check_wire_ranges(wire).ok());
  const auto message = [&] {
    const auto s = check_wire_ranges(wire);
    return s.ok() ? std::string() : s.error().message;
  };
  wire.reference_tf = "fedcba9876543210";  // another TF's reference
  CHECK_THAT(message(), Catch::Contains("reference_tf: the quality is against another transfer function's reference"));
  wire.reference_tf = wire.tf_fingerprint;
  wire.reference_pending = true;
  CHECK_THAT(message(), Catch::Contains("reference_pending"));
  wire.reference_pending = false;
  wire.tf_fingerprint = "0123456789ABCDEF";
  CHECK_THAT(message(), Catch::Contains("tf_fingerprint: must be empty or 16 hex digits"));
}
