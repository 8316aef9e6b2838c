#include "common/metric_record.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>
#include <utility>

#include "common/strict_json.hpp"

namespace voltune {

using nlohmann::json;

namespace {

constexpr const char* kClock = "CLOCK_MONOTONIC";

template <class T>
json optional_json(const std::optional<T>& value) {
  if (!value) return nullptr;
  if constexpr (std::is_floating_point_v<T>) {
    return number_or_inf(*value);
  } else {
    return *value;
  }
}

// An integral JSON number that fits T (floats such as 3.0 are refused).
template <class T>
std::optional<T> integer_value(const json& v) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (std::in_range<T>(u)) return static_cast<T>(u);
  } else if (v.is_number_integer()) {
    const auto s = v.get<std::int64_t>();
    if (std::in_range<T>(s)) return static_cast<T>(s);
  }
  return std::nullopt;
}

constexpr std::uint64_t kU32Max = std::numeric_limits<std::uint32_t>::max();

// [a, b, ...] of unsigned 32-bit integers, one per output.
void read_uints(JsonReader& r, std::string_view key, std::initializer_list<std::uint32_t*> outs) {
  const json* v = r.value(key, json::value_t::array);
  if (v && v->size() != outs.size()) {
    r.fail(r.path(key), "must be an array of " + std::to_string(outs.size()) + " unsigned 32-bit integers");
  }
  std::size_t i = 0;
  for (std::uint32_t* out : outs) {
    if (!v || !r.ok()) return;
    *out = static_cast<std::uint32_t>(r.uint_at((*v)[i], r.path(key) + "[" + std::to_string(i) + "]", 0, kU32Max));
    ++i;
  }
}

glm::dvec3 read_vec3(JsonReader& r, std::string_view key) {
  const auto v = r.measured_array(key, 3);
  return {v[0], v[1], v[2]};
}

void read_camera(JsonReader r, Camera& c) {
  c.eye = read_vec3(r, "eye");
  c.forward = read_vec3(r, "forward");
  c.up = read_vec3(r, "up");
  c.fovy_deg = r.measured("fovy");
}

void read_breakdown(JsonReader r, FrameBreakdown& b) {
  b.upload_ms = r.measured("upload_ms");
  b.gpu_ms = r.measured("gpu_ms");
  b.readback_ms = r.measured("readback_ms");
  b.quality_ms = r.measured("quality_ms");
  b.blend_ms = r.measured("blend_ms");
  b.present_ms = r.measured("present_ms");
}

Status check_version(const json& j, const std::string& what, int& version) {
  const auto it = j.find("record_version");
  if (it == j.end()) return make_error(what + ": missing field 'record_version'");
  const auto v = integer_value<int>(*it);
  if (!v) return make_error(what + ": field 'record_version' must be an integer");
  if (*v > kMetricRecordVersion) {
    return make_error(what + ": record_version " + std::to_string(*v) + " is newer than this reader (" +
                      std::to_string(kMetricRecordVersion) + ")");
  }
  if (*v < 1) return make_error(what + ": record_version " + std::to_string(*v) + " is not valid");
  version = *v;
  return ok_status();
}

Status check_util(const MetricRecord& r, const std::string& what) {
  const std::string& s = r.util_source;
  if (s != "nvml" && s != "cpu" && s != "none") {
    return make_error(what + ": field 'util_source' must be \"nvml\", \"cpu\" or \"none\", not \"" + s + "\"");
  }
  if (r.util && s == "none") {
    return make_error(what + ": field 'util' is set but 'util_source' is \"none\"");
  }
  return ok_status();
}

}  // namespace

json number_or_inf(double value) {
  if (std::isnan(value)) return nullptr;
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return value;
}

Result<double> number_or_inf_from_json(const json& j, const std::string& what) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const auto& s = j.get_ref<const std::string&>();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
  }
  return make_error(what + ": expected a number, \"inf\" or \"-inf\"");
}

json to_json(const MetricRecord& r) {
  const PixelRect& t = r.view.tile;
  const LowResGrid& g = r.lowres;
  const FrameBreakdown& b = r.breakdown;
  return {
      {"record_version", r.record_version},
      {"node", r.node},
      {"frame_id", r.frame_id},
      {"start_ns", r.start_ns},
      {"end_ns", r.end_ns},
      {"gpu_start_ns", optional_json(r.gpu_start_ns)},
      {"gpu_end_ns", optional_json(r.gpu_end_ns)},
      {"clock", kClock},
      {"device", r.device},
      {"subgroup_size", r.subgroup_size},
      {"variant", r.variant},
      {"variant_notes", r.variant_notes},
      {"volume", r.volume},
      {"transfer_function", r.transfer_function},
      {"camera", r.camera.to_json()},
      {"wall", {r.view.wall_width, r.view.wall_height}},
      {"tile", {t.x, t.y, t.width, t.height}},
      {"lowres",
       {{"grid", {g.grid_width, g.grid_height}}, {"origin", {g.origin_x, g.origin_y}}, {"size", {g.width, g.height}}}},
      {"params", r.params.to_json()},
      {"time_ms", optional_json(r.time_ms)},
      {"upscale_ms", optional_json(r.upscale_ms)},
      {"frame_ms", number_or_inf(r.frame_ms)},
      {"breakdown",
       {{"upload_ms", number_or_inf(b.upload_ms)},
        {"gpu_ms", number_or_inf(b.gpu_ms)},
        {"readback_ms", number_or_inf(b.readback_ms)},
        {"quality_ms", number_or_inf(b.quality_ms)},
        {"blend_ms", number_or_inf(b.blend_ms)},
        {"present_ms", number_or_inf(b.present_ms)}}},
      {"util", optional_json(r.util)},
      {"util_source", r.util_source},
      {"rays", optional_json(r.rays)},
      {"samples", optional_json(r.samples)},
      {"non_empty", optional_json(r.non_empty)},
      {"ert_rays", optional_json(r.ert_rays)},
      {"ert_percent", optional_json(r.ert_percent)},
      {"td", optional_json(r.td)},
      {"iterations", optional_json(r.iterations)},
      {"psnr", optional_json(r.psnr)},
      {"mssim", optional_json(r.mssim)},
      {"ssim", optional_json(r.ssim)},
      {"mssim_scales", optional_json(r.mssim_scales)},
      {"reference", r.reference},
      {"reference_ms", optional_json(r.reference_ms)},
      {"tf_fingerprint", r.tf_fingerprint},
      {"reference_tf", r.reference_tf},
      {"reference_pending", r.reference_pending},
      {"frames", r.frames},
      {"frame_ms_min", optional_json(r.frame_ms_min)},
      {"frame_ms_max", optional_json(r.frame_ms_max)},
      {"time_ms_min", optional_json(r.time_ms_min)},
      {"time_ms_max", optional_json(r.time_ms_max)},
      {"predicted_ms", optional_json(r.predicted_ms)},
      {"refine_pass", optional_json(r.refine_pass)},
      {"refine_passes", optional_json(r.refine_passes)},
  };
}

Result<MetricRecord> metric_record_from_json(const json& j, const std::string& what) {
  if (!j.is_object()) return make_error(what + ": a metric record must be a JSON object");
  MetricRecord r;
  // The version first: a newer record may not have the fields read below.
  if (Status s = check_version(j, what, r.record_version); !s.ok()) return s.error();

  // Keys beyond these are ignored: a later minor addition to version 1 stays readable.
  JsonReader f(j, what, JsonReader::kAnyKey);
  const auto any = JsonReader::Keys(JsonReader::kAnyKey);
  const std::size_t kText = std::numeric_limits<std::size_t>::max();
  r.node = f.string("node", 0, kText);
  r.frame_id = f.uint("frame_id", 0, std::numeric_limits<std::uint64_t>::max());
  r.start_ns = f.integer("start_ns", std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max());
  r.end_ns = f.integer("end_ns", std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max());
  r.gpu_start_ns = f.integer_or_null<std::int64_t>("gpu_start_ns");
  r.gpu_end_ns = f.integer_or_null<std::int64_t>("gpu_end_ns");
  if (const std::string clock = f.string("clock", 0, kText); f.ok() && clock != kClock) {
    f.fail("clock", std::string("must be \"") + kClock + "\"");
  }
  r.device = f.string("device", 0, kText);
  r.subgroup_size = static_cast<std::uint32_t>(f.uint("subgroup_size", 0, kU32Max));
  r.variant = f.string("variant", 0, kText);
  r.variant_notes = f.strings("variant_notes");
  r.volume = f.string("volume", 0, kText);
  r.transfer_function = f.string("transfer_function", 0, kText);
  read_camera(f.object("camera", any), r.camera);
  read_uints(f, "wall", {&r.view.wall_width, &r.view.wall_height});
  PixelRect& t = r.view.tile;
  read_uints(f, "tile", {&t.x, &t.y, &t.width, &t.height});
  JsonReader lowres = f.object("lowres", any);
  LowResGrid& g = r.lowres;
  read_uints(lowres, "grid", {&g.grid_width, &g.grid_height});
  read_uints(lowres, "origin", {&g.origin_x, &g.origin_y});
  read_uints(lowres, "size", {&g.width, &g.height});
  read_params(f, "params", r.params, ParamsForm::Full, /*extra_keys_ok=*/true);
  r.time_ms = f.measured_or_null("time_ms");
  r.upscale_ms = f.measured_or_null("upscale_ms");
  r.frame_ms = f.measured("frame_ms");
  read_breakdown(f.object("breakdown", any), r.breakdown);
  r.util = f.measured_or_null("util");
  r.util_source = f.string("util_source", 0, kText);
  r.rays = f.uint_or_null("rays");
  r.samples = f.uint_or_null("samples");
  r.non_empty = f.uint_or_null("non_empty");
  r.ert_rays = f.uint_or_null("ert_rays");
  r.ert_percent = f.measured_or_null("ert_percent");
  r.td = f.uint_or_null("td");
  r.iterations = f.uint_or_null("iterations");
  r.psnr = f.measured_or_null("psnr");
  r.mssim = f.measured_or_null("mssim");
  r.ssim = f.measured_or_null("ssim");
  r.mssim_scales = f.integer_or_null<int>("mssim_scales");
  r.reference = f.string("reference", 0, kText);
  r.reference_ms = f.measured_or_null("reference_ms");
  r.frames = static_cast<std::uint32_t>(f.uint("frames", 0, kU32Max));
  r.frame_ms_min = f.measured_or_null("frame_ms_min");
  r.frame_ms_max = f.measured_or_null("frame_ms_max");
  r.time_ms_min = f.measured_or_null("time_ms_min");
  r.time_ms_max = f.measured_or_null("time_ms_max");
  // Added after version 1's first files: absent reads as null.
  if (f.has("predicted_ms")) r.predicted_ms = f.measured_or_null("predicted_ms");
  if (f.has("refine_pass")) r.refine_pass = f.uint_or_null("refine_pass");
  if (f.has("refine_passes")) r.refine_passes = f.uint_or_null("refine_passes");
  if (f.has("tf_fingerprint")) r.tf_fingerprint = f.string("tf_fingerprint", 0, kText);
  if (f.has("reference_tf")) r.reference_tf = f.string("reference_tf", 0, kText);
  if (f.has("reference_pending")) r.reference_pending = f.boolean("reference_pending");
  if (r.refine_pass.has_value() != r.refine_passes.has_value() ||
      (r.refine_pass && *r.refine_pass >= *r.refine_passes)) {
    return make_error(what + ": refine_pass must be below refine_passes, and both set or both null");
  }
  if (!f.ok()) return f.error();
  if (Status s = check_util(r, what); !s.ok()) return s.error();
  return r;
}

namespace {

// First failure wins; each check names its field.
class RangeCheck {
 public:
  void number(const char* field, double v, double lo, double hi) {
    if (!error_ && !(v >= lo && v <= hi)) {
      error_ = std::string(field) + ": " + json_number(v) + " is outside [" + json_number(lo) + ", " +
               json_number(hi) + "]";
    }
  }
  void number(const char* field, const std::optional<double>& v, double lo, double hi) {
    if (v) number(field, *v, lo, hi);
  }
  void at_most(const char* field, const std::optional<std::uint64_t>& v, std::uint64_t hi, const char* bound) {
    if (!error_ && v && *v > hi) {
      error_ = std::string(field) + ": " + std::to_string(*v) + " exceeds " + bound + " (" + std::to_string(hi) + ")";
    }
  }
  void text(const char* field, const std::string& v, std::size_t max) {
    if (!error_ && v.size() > max) error_ = std::string(field) + ": longer than " + std::to_string(max) + " bytes";
  }
  void require(bool ok, const std::string& message) {
    if (!error_ && !ok) error_ = message;
  }
  Status status() const { return error_ ? Status(make_error(*error_)) : ok_status(); }

 private:
  static std::string json_number(double v) {
    if (std::isnan(v)) return "NaN";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    std::ostringstream out;
    out << v;
    return out.str();
  }
  std::optional<std::string> error_;
};

// Empty, or tf_fingerprint_hex()'s 16 lowercase hex digits.
bool is_fingerprint(const std::string& s) {
  if (s.empty()) return true;
  return s.size() == 16 && std::all_of(s.begin(), s.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

}  // namespace

Status check_wire_ranges(const MetricRecord& r) {
  constexpr double kMaxMs = 1e9;
  constexpr std::uint64_t kMaxCount = std::uint64_t{1} << 53;  // exact in a double
  RangeCheck c;
  c.require(r.frame_id >= 1, "frame_id: must be >= 1");
  c.require(r.start_ns >= 0 && r.end_ns >= r.start_ns, "start_ns, end_ns: must satisfy 0 <= start_ns <= end_ns");
  c.require(!r.gpu_start_ns || !r.gpu_end_ns || (*r.gpu_start_ns >= 0 && *r.gpu_end_ns >= *r.gpu_start_ns),
            "gpu_start_ns, gpu_end_ns: must satisfy 0 <= gpu_start_ns <= gpu_end_ns");
  c.require(r.subgroup_size <= 1024, "subgroup_size: must be at most 1024");
  c.text("device", r.device, 256);
  c.text("variant", r.variant, 512);
  c.require(r.variant_notes.size() <= 64, "variant_notes: more than 64 entries");
  for (const auto& note : r.variant_notes) c.text("variant_notes[]", note, 512);
  c.text("volume", r.volume, 4096);
  c.text("transfer_function", r.transfer_function, 256);
  c.text("reference", r.reference, 4096);
  if (auto s = validate(r.view); !s) c.require(false, "view: " + s.error().message);
  if (auto s = validate(r.params); !s) c.require(false, "params: " + s.error().message);
  c.number("frame_ms", r.frame_ms, 0.0, kMaxMs);
  c.number("time_ms", r.time_ms, 0.0, kMaxMs);
  c.number("upscale_ms", r.upscale_ms, 0.0, kMaxMs);
  const FrameBreakdown& b = r.breakdown;
  c.number("breakdown.upload_ms", b.upload_ms, 0.0, kMaxMs);
  c.number("breakdown.gpu_ms", b.gpu_ms, 0.0, kMaxMs);
  c.number("breakdown.readback_ms", b.readback_ms, 0.0, kMaxMs);
  c.number("breakdown.quality_ms", b.quality_ms, 0.0, kMaxMs);
  c.number("breakdown.blend_ms", b.blend_ms, 0.0, kMaxMs);
  c.number("breakdown.present_ms", b.present_ms, 0.0, kMaxMs);
  c.number("util", r.util, 0.0, 100.0);
  const std::uint64_t grid = std::uint64_t{r.lowres.width} * r.lowres.height;
  // low_res_grid keeps one sample of margin before and two after the tile's
  // samples: at imageFactor 1 an interior tile's grid is (w + 3) x (h + 3).
  const std::uint64_t tile = std::uint64_t{r.view.tile.width + 3} * (r.view.tile.height + 3);
  c.require(grid <= tile, "lowres.size: more samples than the tile has pixels");
  c.at_most("rays", r.rays, grid, "the samples of the low-resolution grid");
  c.at_most("samples", r.samples, kMaxCount, "2^53");
  c.at_most("iterations", r.iterations, kMaxCount, "2^53");
  c.at_most("td", r.td, kMaxCount, "2^53");
  if (r.samples) c.at_most("non_empty", r.non_empty, *r.samples, "samples");
  if (r.rays) c.at_most("ert_rays", r.ert_rays, *r.rays, "rays");
  c.number("ert_percent", r.ert_percent, 0.0, 100.0);
  c.number("psnr", r.psnr, 0.0, std::numeric_limits<double>::infinity());
  c.number("mssim", r.mssim, -1.0, 1.0);
  c.number("ssim", r.ssim, -1.0, 1.0);
  c.require(!r.mssim_scales || (*r.mssim_scales >= 0 && *r.mssim_scales <= 5), "mssim_scales: must be in 0..5");
  c.number("reference_ms", r.reference_ms, 0.0, kMaxMs);
  c.require(is_fingerprint(r.tf_fingerprint), "tf_fingerprint: must be empty or 16 hex digits");
  c.require(is_fingerprint(r.reference_tf), "reference_tf: must be empty or 16 hex digits");
  // Quality is measured against a reference of the frame's own TF only.
  c.require(!r.psnr || r.reference_tf.empty() || r.tf_fingerprint.empty() || r.reference_tf == r.tf_fingerprint,
            "reference_tf: the quality is against another transfer function's reference (" + r.reference_tf +
                ", the frame's is " + r.tf_fingerprint + ")");
  c.require(!(r.reference_pending && r.psnr), "reference_pending: set while the record has quality");
  c.require(r.frames >= 1 && r.frames <= 1'000'000, "frames: must be in 1..1000000");
  c.number("frame_ms_min", r.frame_ms_min, 0.0, kMaxMs);
  c.number("frame_ms_max", r.frame_ms_max, 0.0, kMaxMs);
  c.number("time_ms_min", r.time_ms_min, 0.0, kMaxMs);
  c.number("time_ms_max", r.time_ms_max, 0.0, kMaxMs);
  c.number("predicted_ms", r.predicted_ms, 0.0, kMaxMs);
  c.require(r.refine_pass.has_value() == r.refine_passes.has_value() &&
                (!r.refine_passes || (*r.refine_passes >= 1 && *r.refine_passes <= 64 && *r.refine_pass < *r.refine_passes)),
            "refine_pass, refine_passes: both or neither, 0 <= refine_pass < refine_passes <= 64");
  return c.status();
}

}  // namespace voltune
