#include "common/metric_record.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>
#include <utility>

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

// ---------------------------------------------------------------------------
// Strict reading. A FieldReader reads the keys of one JSON object into typed
// fields; the first failure is kept (later reads become no-ops), so the parser
// below is a flat list of read() calls instead of a ladder of early returns.

template <class T>
constexpr const char* integer_kind() {
  if constexpr (std::is_unsigned_v<T>) {
    return sizeof(T) >= 8 ? "an unsigned integer" : "an unsigned 32-bit integer";
  } else {
    return sizeof(T) >= 8 ? "an integer" : "a 32-bit integer";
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

// A double that is not optional. Null reads as NaN: that is how a NaN leaves
// to_json() (JSON has none), and every record the writer produced must read back.
std::optional<double> required_double(const json& v) {
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (auto d = number_or_inf_from_json(v, ""); d.ok()) return *d;
  return std::nullopt;
}

class FieldReader {
 public:
  FieldReader(const json& object, const std::string& what, std::string prefix,
              std::optional<Error>& error)
      : object_(object), what_(what), prefix_(std::move(prefix)), error_(error) {}

  // A nested object, its keys named "outer.inner" in messages.
  FieldReader object(const char* key) {
    static const json empty = json::object();
    const json* v = find(key);
    if (v && !v->is_object()) fail(key, "must be an object");
    return FieldReader(v && v->is_object() ? *v : empty, what_, prefix_ + key + ".", error_);
  }

  void read(const char* key, std::string& out) {
    if (const json* v = find(key)) {
      if (v->is_string()) out = v->get<std::string>();
      else fail(key, "must be a string");
    }
  }

  void read(const char* key, bool& out) {
    if (const json* v = find(key)) {
      if (v->is_boolean()) out = v->get<bool>();
      else fail(key, "must be true or false");
    }
  }

  void read(const char* key, double& out) {
    if (const json* v = find(key)) {
      if (auto d = required_double(*v)) out = *d;
      else fail(key, "must be a number, \"inf\", \"-inf\" or null");
    }
  }

  void read(const char* key, std::optional<double>& out) {
    if (const json* v = find(key)) {
      if (v->is_null()) out.reset();
      else if (auto d = number_or_inf_from_json(*v, ""); d.ok()) out = *d;
      else fail(key, "must be a number, \"inf\", \"-inf\" or null");
    }
  }

  template <class T>
    requires std::is_integral_v<T>
  void read(const char* key, T& out) {
    if (const json* v = find(key)) {
      if (auto i = integer_value<T>(*v)) out = *i;
      else fail(key, std::string("must be ") + integer_kind<T>());
    }
  }

  template <class T>
    requires std::is_integral_v<T>
  void read(const char* key, std::optional<T>& out) {
    if (const json* v = find(key)) {
      if (v->is_null()) out.reset();
      else if (auto i = integer_value<T>(*v)) out = *i;
      else fail(key, std::string("must be ") + integer_kind<T>() + " or null");
    }
  }

  void read(const char* key, std::vector<std::string>& out) {
    if (const json* v = find(key)) {
      bool ok = v->is_array();
      for (std::size_t i = 0; ok && i < v->size(); ++i) ok = (*v)[i].is_string();
      if (ok) out = v->get<std::vector<std::string>>();
      else fail(key, "must be an array of strings");
    }
  }

  void read(const char* key, glm::dvec3& out) {
    if (const json* v = find(key)) {
      bool ok = v->is_array() && v->size() == 3;
      for (std::size_t i = 0; ok && i < 3; ++i) ok = required_double((*v)[i]).has_value();
      if (ok) out = {*required_double((*v)[0]), *required_double((*v)[1]), *required_double((*v)[2])};
      else fail(key, "must be an array of 3 numbers");
    }
  }

  // [a, b, ...] of unsigned 32-bit integers, one per output.
  void read_uints(const char* key, std::initializer_list<std::uint32_t*> outs) {
    if (const json* v = find(key)) {
      bool ok = v->is_array() && v->size() == outs.size();
      for (std::size_t i = 0; ok && i < outs.size(); ++i) ok = integer_value<std::uint32_t>((*v)[i]).has_value();
      if (!ok) {
        fail(key, "must be an array of " + std::to_string(outs.size()) + " unsigned 32-bit integers");
        return;
      }
      std::size_t i = 0;
      for (std::uint32_t* out : outs) *out = *integer_value<std::uint32_t>((*v)[i++]);
    }
  }

  bool has(const char* key) const { return object_.contains(key); }

  void fail(const char* key, const std::string& why) {
    if (!error_) error_ = make_error(what_ + ": field '" + prefix_ + key + "' " + why);
  }

 private:
  // The value of `key`, or nullptr (and the error) when it is missing or an
  // earlier field failed.
  const json* find(const char* key) {
    if (error_) return nullptr;
    const auto it = object_.find(key);
    if (it == object_.end()) {
      error_ = make_error(what_ + ": missing field '" + prefix_ + key + "'");
      return nullptr;
    }
    return &*it;
  }

  const json& object_;
  const std::string& what_;
  std::string prefix_;
  std::optional<Error>& error_;
};

void read_camera(FieldReader f, Camera& c) {
  f.read("eye", c.eye);
  f.read("forward", c.forward);
  f.read("up", c.up);
  f.read("fovy", c.fovy_deg);
}

void read_params(FieldReader f, RenderParams& p) {
  f.read("sampleDist", p.sample_dist);
  f.read("imageFactor", p.image_factor);
  f.read("ert", p.ert);
  f.read("ertThreshold", p.ert_threshold);
  f.read("ess", p.ess);
  f.read("essFactor", p.ess_factor);
  f.read("adaptive", p.adaptive);
  f.read("shading", p.shading);
  // Added within version 1: records written before them lack the keys.
  if (f.has("essGrid")) f.read("essGrid", p.ess_grid);
  if (f.has("gradients")) {
    std::string g;
    f.read("gradients", g);
    if (auto parsed = parse_gradient_source(g)) p.gradients = *parsed;
    else f.fail("gradients", "must be auto, central or precomputed");
  }
  f.read("background", p.background);
  FieldReader l = f.object("lighting");
  l.read("ambient", p.lighting.ambient);
  l.read("diffuse", p.lighting.diffuse);
  l.read("specular", p.lighting.specular);
  l.read("shininess", p.lighting.shininess);
}

void read_breakdown(FieldReader f, FrameBreakdown& b) {
  f.read("upload_ms", b.upload_ms);
  f.read("gpu_ms", b.gpu_ms);
  f.read("readback_ms", b.readback_ms);
  f.read("quality_ms", b.quality_ms);
  f.read("blend_ms", b.blend_ms);
  f.read("present_ms", b.present_ms);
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
      {"frames", r.frames},
      {"frame_ms_min", optional_json(r.frame_ms_min)},
      {"frame_ms_max", optional_json(r.frame_ms_max)},
      {"time_ms_min", optional_json(r.time_ms_min)},
      {"time_ms_max", optional_json(r.time_ms_max)},
  };
}

Result<MetricRecord> metric_record_from_json(const json& j, const std::string& what) {
  if (!j.is_object()) return make_error(what + ": a metric record must be a JSON object");
  MetricRecord r;
  // The version first: a newer record may not have the fields read below.
  if (Status s = check_version(j, what, r.record_version); !s.ok()) return s.error();

  std::optional<Error> error;
  FieldReader f(j, what, "", error);
  f.read("node", r.node);
  f.read("frame_id", r.frame_id);
  f.read("start_ns", r.start_ns);
  f.read("end_ns", r.end_ns);
  f.read("gpu_start_ns", r.gpu_start_ns);
  f.read("gpu_end_ns", r.gpu_end_ns);
  std::string clock;
  f.read("clock", clock);
  if (!error && clock != kClock) f.fail("clock", std::string("must be \"") + kClock + "\"");
  f.read("device", r.device);
  f.read("subgroup_size", r.subgroup_size);
  f.read("variant", r.variant);
  f.read("variant_notes", r.variant_notes);
  f.read("volume", r.volume);
  f.read("transfer_function", r.transfer_function);
  read_camera(f.object("camera"), r.camera);
  f.read_uints("wall", {&r.view.wall_width, &r.view.wall_height});
  PixelRect& t = r.view.tile;
  f.read_uints("tile", {&t.x, &t.y, &t.width, &t.height});
  FieldReader lowres = f.object("lowres");
  LowResGrid& g = r.lowres;
  lowres.read_uints("grid", {&g.grid_width, &g.grid_height});
  lowres.read_uints("origin", {&g.origin_x, &g.origin_y});
  lowres.read_uints("size", {&g.width, &g.height});
  read_params(f.object("params"), r.params);
  f.read("time_ms", r.time_ms);
  f.read("upscale_ms", r.upscale_ms);
  f.read("frame_ms", r.frame_ms);
  read_breakdown(f.object("breakdown"), r.breakdown);
  f.read("util", r.util);
  f.read("util_source", r.util_source);
  f.read("rays", r.rays);
  f.read("samples", r.samples);
  f.read("non_empty", r.non_empty);
  f.read("ert_rays", r.ert_rays);
  f.read("ert_percent", r.ert_percent);
  f.read("td", r.td);
  f.read("iterations", r.iterations);
  f.read("psnr", r.psnr);
  f.read("mssim", r.mssim);
  f.read("ssim", r.ssim);
  f.read("mssim_scales", r.mssim_scales);
  f.read("reference", r.reference);
  f.read("reference_ms", r.reference_ms);
  f.read("frames", r.frames);
  f.read("frame_ms_min", r.frame_ms_min);
  f.read("frame_ms_max", r.frame_ms_max);
  f.read("time_ms_min", r.time_ms_min);
  f.read("time_ms_max", r.time_ms_max);
  if (error) return *error;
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
  const std::uint64_t tile = std::uint64_t{r.view.tile.width + 2} * (r.view.tile.height + 2);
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
  c.require(r.frames >= 1 && r.frames <= 1'000'000, "frames: must be in 1..1000000");
  c.number("frame_ms_min", r.frame_ms_min, 0.0, kMaxMs);
  c.number("frame_ms_max", r.frame_ms_max, 0.0, kMaxMs);
  c.number("time_ms_min", r.time_ms_min, 0.0, kMaxMs);
  c.number("time_ms_max", r.time_ms_max, 0.0, kMaxMs);
  return c.status();
}

}  // namespace voltune
