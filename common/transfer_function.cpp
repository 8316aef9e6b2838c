#include "common/transfer_function.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include <nlohmann/json.hpp>

#include "common/paraview_tf.hpp"
#include "common/strict_json.hpp"

namespace voltune {

glm::dvec4 TransferFunction::evaluate(double value) const {
  assert(!points.empty());
  if (value <= points.front().value) return points.front().rgba;
  if (value >= points.back().value) return points.back().rgba;
  const auto upper = std::upper_bound(points.begin(), points.end(), value,
                                      [](double v, const TfPoint& p) { return v < p.value; });
  const TfPoint& hi = *upper;
  const TfPoint& lo = *(upper - 1);
  const double t = (value - lo.value) / (hi.value - lo.value);
  return lo.rgba + (hi.rgba - lo.rgba) * t;
}

std::vector<glm::vec4> TransferFunction::bake(std::size_t n) const {
  assert(n >= 2);
  std::vector<glm::vec4> table(n);
  for (std::size_t i = 0; i < n; ++i) {
    table[i] = glm::vec4(evaluate(static_cast<double>(i) / static_cast<double>(n - 1)));
  }
  return table;
}

bool TransferFunction::has_transparent_range() const {
  // Piecewise linear: alpha is 0 somewhere in [0, 1] iff it is 0 at a control
  // point or at the domain ends (which are clamped to the end points).
  return std::any_of(points.begin(), points.end(), [](const TfPoint& p) { return p.rgba.a <= 0.0; });
}

double TransferFunction::max_opacity() const {
  double m = 0.0;
  for (const auto& p : points) m = std::max(m, p.rgba.a);
  return m;
}

nlohmann::json TransferFunction::to_json() const {
  nlohmann::json pts = nlohmann::json::array();
  for (const auto& p : points) pts.push_back({p.value, p.rgba.r, p.rgba.g, p.rgba.b, p.rgba.a});
  return {{"name", name}, {"points", pts}};
}

std::uint64_t tf_fingerprint(const TransferFunction& tf) {
  const std::string text = tf.to_json()["points"].dump();
  std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a/64 offset basis
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;  // FNV prime
  }
  return h;
}

std::string tf_fingerprint_hex(const TransferFunction& tf) {
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(tf_fingerprint(tf)));
  return hex;
}

Status validate(const TransferFunction& tf, const std::string& what) {
  if (tf.points.empty()) return make_error(what + ": transfer function has no control points");
  for (std::size_t i = 0; i < tf.points.size(); ++i) {
    const auto& p = tf.points[i];
    const std::string at = what + ": control point " + std::to_string(i);
    if (!std::isfinite(p.value) || p.value < 0.0 || p.value > 1.0) {
      return make_error(at + ": value must be in [0, 1]");
    }
    for (int c = 0; c < 4; ++c) {
      if (!std::isfinite(p.rgba[c]) || p.rgba[c] < 0.0 || p.rgba[c] > 1.0) {
        return make_error(at + ": colour and opacity components must be in [0, 1]");
      }
    }
    if (i > 0 && !(p.value > tf.points[i - 1].value)) {
      return make_error(at + ": values must be strictly increasing");
    }
  }
  return ok_status();
}

namespace {

TransferFunction make(std::string name, std::vector<std::array<double, 5>> rows) {
  TransferFunction tf{std::move(name), {}};
  for (const auto& r : rows) tf.points.push_back({r[0], {r[1], r[2], r[3], r[4]}});
  return tf;
}

const std::map<std::string, TransferFunction, std::less<>>& presets() {
  static const std::map<std::string, TransferFunction, std::less<>> table = [] {
    std::map<std::string, TransferFunction, std::less<>> t;
    // Marschner-Lobb: one iso-band around 0.5, transparent elsewhere.
    t["ml"] = make("ml", {{0.0, 0, 0, 0, 0}, {0.35, 0.2, 0.4, 1.0, 0},
                          {0.5, 1.0, 0.9, 0.6, 0.6}, {0.65, 1.0, 0.3, 0.1, 0},
                          {1.0, 0, 0, 0, 0}});
    // Jet: empty surroundings transparent, shear layer faint, core bright.
    t["jet"] = make("jet", {{0.0, 0, 0, 0, 0}, {0.08, 0.1, 0.2, 0.8, 0},
                            {0.3, 0.1, 0.6, 1.0, 0.05}, {0.6, 1.0, 0.8, 0.2, 0.25},
                            {1.0, 1.0, 0.2, 0.1, 0.6}});
    // CT: air and soft tissue transparent, bone opaque.
    t["ct-bone"] = make("ct-bone", {{0.0, 0, 0, 0, 0}, {0.25, 0.8, 0.5, 0.4, 0},
                                    {0.35, 0.9, 0.6, 0.5, 0.05}, {0.5, 1.0, 0.95, 0.85, 0.6},
                                    {1.0, 1.0, 1.0, 1.0, 0.9}});
    // MR: background transparent, tissue in warm tones.
    t["mr"] = make("mr", {{0.0, 0, 0, 0, 0}, {0.12, 0.5, 0.3, 0.2, 0},
                          {0.4, 0.9, 0.6, 0.4, 0.15}, {1.0, 1.0, 1.0, 0.9, 0.7}});
    t["grey"] = make("grey", {{0.0, 0, 0, 0, 0}, {1.0, 1, 1, 1, 0.5}});
    t["opaque"] = make("opaque", {{0.0, 1, 1, 1, 1}, {1.0, 1, 1, 1, 1}});
    t["transparent"] = make("transparent", {{0.0, 1, 1, 1, 0}, {1.0, 1, 1, 1, 0}});
    return t;
  }();
  return table;
}

}  // namespace

std::vector<std::string> transfer_function_presets() {
  std::vector<std::string> names;
  for (const auto& [name, tf] : presets()) names.push_back(name);
  return names;
}

Result<TransferFunction> preset_transfer_function(std::string_view name) {
  const auto it = presets().find(name);
  if (it == presets().end()) {
    std::string list;
    for (const auto& n : transfer_function_presets()) list += (list.empty() ? "" : ", ") + n;
    return make_error("unknown transfer-function preset '" + std::string(name) +
                      "' (presets: " + list + "; or give a JSON file)");
  }
  return it->second;
}

Result<TransferFunction> transfer_function_from_json(const nlohmann::json& j,
                                                     const std::string& what) {
  if (!j.is_object() || !j.contains("points") || !j["points"].is_array()) {
    return make_error(what + ": expected an object with a \"points\" array");
  }
  TransferFunction tf;
  tf.name = what;
  if (const auto name = j.find("name"); name != j.end()) {
    // j.value() would throw a type_error for a number or null. The bound
    // leaves room for a file path, the name of a TF read from a file.
    if (!name->is_string() || name->get_ref<const std::string&>().size() > 4096) {
      return make_error(what + ": \"name\" must be a string of at most 4096 bytes");
    }
    tf.name = name->get<std::string>();
  }
  std::size_t i = 0;
  for (const auto& p : j["points"]) {
    const std::string at = what + ": points[" + std::to_string(i++) + "]";
    TfPoint point;
    if (p.is_array()) {
      if (p.size() != 5 || !std::all_of(p.begin(), p.end(), [](const auto& x) { return x.is_number(); })) {
        return make_error(at + ": expected [value, r, g, b, a] numbers");
      }
      point.value = p[0].get<double>();
      for (int c = 0; c < 4; ++c) point.rgba[c] = p[static_cast<std::size_t>(c) + 1].get<double>();
    } else if (p.is_object() && p.contains("value") && p["value"].is_number() &&
               p.contains("rgba") && p["rgba"].is_array() && p["rgba"].size() == 4) {
      point.value = p["value"].get<double>();
      for (int c = 0; c < 4; ++c) {
        const auto& comp = p["rgba"][static_cast<std::size_t>(c)];
        if (!comp.is_number()) return make_error(at + ": rgba must hold 4 numbers");
        point.rgba[c] = comp.get<double>();
      }
    } else {
      return make_error(at + ": expected [v, r, g, b, a] or {\"value\": v, \"rgba\": [r, g, b, a]}");
    }
    tf.points.push_back(point);
  }
  if (auto s = validate(tf, what); !s) return s.error();
  return tf;
}

Result<TransferFunction> load_transfer_function(std::string_view preset_or_file) {
  if (presets().find(preset_or_file) != presets().end()) return preset_transfer_function(preset_or_file);
  std::string path(preset_or_file);
  std::optional<std::string_view> preset_name;  // FILE.json#Name: a ParaView preset by name
  if (path_missing(path)) {
    // The first '#' after which the part before names something (a path may hold '#' too).
    for (auto hash = preset_or_file.find('#'); hash != std::string_view::npos;
         hash = preset_or_file.find('#', hash + 1)) {
      if (hash > 0 && !path_missing(std::string(preset_or_file.substr(0, hash)))) {
        path = std::string(preset_or_file.substr(0, hash));
        preset_name = preset_or_file.substr(hash + 1);
        break;
      }
    }
  }
  if (path_missing(path)) {
    auto preset = preset_transfer_function(preset_or_file);
    return make_error("transfer function '" + path + "' is neither a readable file nor a preset: " +
                      preset.error().message);
  }
  auto j = read_json_file(path);  // directories, duplicate keys, deep nesting: errors
  if (!j) return j.error();
  if (is_paraview_preset_json(*j)) return transfer_function_from_paraview_json(*j, path, preset_name);
  if (preset_name) {
    return make_error(path + ": '#" + std::string(*preset_name) +
                      "' picks a preset of a ParaView preset file (a JSON array), and this is voltune's own "
                      "transfer-function file");
  }
  return transfer_function_from_json(*j, path);
}

std::string transfer_function_help() {
  std::string names;
  for (const auto& name : transfer_function_presets()) names += (names.empty() ? "" : ", ") + name;
  return "a preset (" + names + "), a voltune JSON file ({\"points\": [[v, r, g, b, a], ...]}) or a ParaView "
         "preset FILE.json[#Name] (exported from ParaView's colour map editor)";
}

std::string default_preset_for(std::string_view volume_spec) {
  if (volume_spec.starts_with("ml:")) return "ml";
  if (volume_spec.starts_with("jet:")) return "jet";
  if (volume_spec.starts_with("sphere:")) return "grey";
  if (volume_spec.find("MR") != std::string_view::npos || volume_spec.ends_with(".mhd")) return "mr";
  return "ct-bone";
}

}  // namespace voltune
