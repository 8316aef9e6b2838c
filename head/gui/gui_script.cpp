#include "head/gui/gui_script.hpp"

#include <algorithm>
#include <fstream>

#include "common/strict_json.hpp"
#include "common/transfer_function.hpp"
#include "head/pcp/axes.hpp"

namespace voltune::gui {

namespace {

Result<std::string> string_at(const nlohmann::json& a, const char* key, const std::string& at) {
  if (!a[key].is_string()) return make_error(at + "." + key + ": expected a string");
  return a[key].get<std::string>();
}

Result<bool> bool_at(const nlohmann::json& a, const char* key, const std::string& at) {
  if (!a[key].is_boolean()) return make_error(at + "." + key + ": expected true or false");
  return a[key].get<bool>();
}

Result<GuiAction> action_from_json(const nlohmann::json& a, const std::string& at) {
  if (!a.is_object()) return make_error(at + ": expected an object");
  static const char* const keys[] = {"frame", "camera", "params", "tf", "capture_reference", "clear", "history",
                                     "aggregation", "colour", "brush", "clear_brushes", "export_csv",
                                     "export_plot", "bookmark", "recall"};
  for (const auto& [key, value] : a.items()) {
    if (std::find(std::begin(keys), std::end(keys), key) == std::end(keys)) {
      return make_error(at + ": unknown key '" + key + "'");
    }
  }
  GuiAction out;
  if (!a.contains("frame") || !a["frame"].is_number_unsigned()) {
    return make_error(at + ".frame: expected a wall frame count >= 0");
  }
  out.frame = a["frame"].get<std::uint64_t>();
  if (a.contains("camera")) {
    auto s = string_at(a, "camera", at);
    if (!s) return s.error();
    auto orbit = parse_orbit(*s, at + ".camera");
    if (!orbit) return orbit.error();
    out.camera = *orbit;
  }
  if (a.contains("params")) {
    if (!a["params"].is_object()) return make_error(at + ".params: expected an object");
    auto checked = apply_params(RenderParams{}, a["params"], at + ".params");
    if (!checked) return checked.error();
    out.params = a["params"];
  }
  if (a.contains("tf")) {
    auto s = string_at(a, "tf", at);
    if (!s) return s.error();
    if (auto tf = preset_transfer_function(*s); !tf) return make_error(at + ".tf: " + tf.error().message);
    out.tf = *s;
  }
  for (auto [key, flag] : {std::pair{"capture_reference", &out.capture_reference}, std::pair{"clear", &out.clear},
                           std::pair{"clear_brushes", &out.clear_brushes}}) {
    if (!a.contains(key)) continue;
    auto b = bool_at(a, key, at);
    if (!b) return b.error();
    *flag = *b;
  }
  if (a.contains("history")) {
    if (!a["history"].is_number_unsigned() || a["history"].get<std::uint64_t>() < 1 ||
        a["history"].get<std::uint64_t>() > 10000) {
      return make_error(at + ".history: expected frames per node, 1..10000");
    }
    out.history = a["history"].get<std::size_t>();
  }
  if (a.contains("aggregation")) {
    auto s = string_at(a, "aggregation", at);
    if (!s) return s.error();
    if (*s != "node" && *s != "global") return make_error(at + ".aggregation: 'node' or 'global', not '" + *s + "'");
    out.aggregation = *s;
  }
  if (a.contains("colour")) {
    auto s = string_at(a, "colour", at);
    if (!s) return s.error();
    if (*s != "node" && *s != "chronological") {
      return make_error(at + ".colour: 'node' or 'chronological', not '" + *s + "'");
    }
    out.colour = *s;
  }
  if (a.contains("brush")) {
    const auto& b = a["brush"];
    if (!b.is_object() || b.size() != 2 || !b.contains("axis") || !b.contains("range") || !b["axis"].is_string() ||
        !b["range"].is_array() || b["range"].size() != 2 || !b["range"][0].is_number() || !b["range"][1].is_number()) {
      return make_error(at + ".brush: expected {\"axis\": KEY, \"range\": [t0, t1]}");
    }
    ScriptBrush brush{b["axis"].get<std::string>(), b["range"][0].get<double>(), b["range"][1].get<double>()};
    if (!pcp::axis_by_key(brush.axis)) return make_error(at + ".brush.axis: no axis '" + brush.axis + "'");
    out.brush = brush;
  }
  for (auto [key, field] : {std::pair{"export_csv", &out.export_csv}, std::pair{"export_plot", &out.export_plot},
                            std::pair{"bookmark", &out.bookmark}, std::pair{"recall", &out.recall}}) {
    if (!a.contains(key)) continue;
    auto s = string_at(a, key, at);
    if (!s) return s.error();
    if (s->empty()) return make_error(at + "." + key + ": must not be empty");
    *field = *s;
  }
  return out;
}

}  // namespace

Result<std::vector<GuiAction>> gui_script_from_json(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array()) return make_error(what + ": expected a JSON list of actions");
  std::vector<GuiAction> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    auto a = action_from_json(j[i], what + ": actions[" + std::to_string(i) + "]");
    if (!a) return a.error();
    out.push_back(std::move(a).value());
  }
  std::stable_sort(out.begin(), out.end(), [](const GuiAction& x, const GuiAction& y) { return x.frame < y.frame; });
  return out;
}

Result<std::vector<GuiAction>> load_gui_script(const std::string& path) {
  auto j = read_json_file(path);  // a directory, duplicate keys, deep nesting: refused
  if (!j) return j.error();
  return gui_script_from_json(*j, path);
}

}  // namespace voltune::gui
