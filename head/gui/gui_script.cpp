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

bool unit_numbers(const nlohmann::json& a, std::size_t from) {
  for (std::size_t i = from; i < a.size(); ++i) {
    if (!a[i].is_number() || !(a[i].get<double>() >= 0.0 && a[i].get<double>() <= 1.0)) return false;
  }
  return true;
}

Result<TfPointEdit> tf_point_edit(const nlohmann::json& e, const std::string& at) {
  const char* const usage =
      ": expected one of {\"add\": [v, r, g, b, a]}, {\"move\": [index, v, alpha]}, {\"delete\": index}, "
      "{\"colour\": [index, r, g, b]} (v, r, g, b, a, alpha in [0, 1])";
  if (!e.is_object() || e.size() != 1) return make_error(at + usage);
  const auto& [key, v] = *e.items().begin();
  TfPointEdit out;
  const auto index_ok = [&](const nlohmann::json& x) { return x.is_number_unsigned() && x.get<std::uint64_t>() < 65536; };
  if (key == "add" && v.is_array() && v.size() == 5 && unit_numbers(v, 0)) {
    out.kind = TfPointEdit::Kind::Add;
    out.value = v[0].get<double>();
    out.rgb = {v[1].get<double>(), v[2].get<double>(), v[3].get<double>()};
    out.alpha = v[4].get<double>();
  } else if (key == "move" && v.is_array() && v.size() == 3 && index_ok(v[0]) && unit_numbers(v, 1)) {
    out.kind = TfPointEdit::Kind::Move;
    out.index = v[0].get<std::size_t>();
    out.value = v[1].get<double>();
    out.alpha = v[2].get<double>();
  } else if (key == "delete" && index_ok(v)) {
    out.kind = TfPointEdit::Kind::Delete;
    out.index = v.get<std::size_t>();
  } else if (key == "colour" && v.is_array() && v.size() == 4 && index_ok(v[0]) && unit_numbers(v, 1)) {
    out.kind = TfPointEdit::Kind::Colour;
    out.index = v[0].get<std::size_t>();
    out.rgb = {v[1].get<double>(), v[2].get<double>(), v[3].get<double>()};
  } else {
    return make_error(at + usage);
  }
  return out;
}

Result<GuiAction> action_from_json(const nlohmann::json& a, const std::string& at) {
  if (!a.is_object()) return make_error(at + ": expected an object");
  static const char* const keys[] = {"frame", "camera", "params", "tf", "capture_reference", "clear", "history",
                                     "aggregation", "colour", "brush", "clear_brushes", "export_csv",
                                     "export_plot", "bookmark", "recall", "tf_points", "tf_point", "tf_undo",
                                     "tf_redo", "export_tf", "export_tf_paraview", "density", "node_bands",
                                     "wall_plot", "hold_budget", "refine_at_rest", "tune_budget",
                                     "refinement_passes"};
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
    if (auto tf = load_transfer_function(*s); !tf) return make_error(at + ".tf: " + tf.error().message);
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
  if (a.contains("density")) {
    auto s = string_at(a, "density", at);
    if (!s) return s.error();
    if (*s != "auto" && *s != "on" && *s != "off") {
      return make_error(at + ".density: 'auto', 'on' or 'off', not '" + *s + "'");
    }
    out.density = *s;
  }
  if (a.contains("hold_budget")) {
    const auto& b = a["hold_budget"];
    if (b.is_boolean() && !b.get<bool>()) {
      out.hold_budget = std::optional<double>(0.0);
    } else if (b.is_number() && b.get<double>() > 0.0 && b.get<double>() <= 1e7) {
      out.hold_budget = std::optional<double>(b.get<double>());
    } else {
      return make_error(at + ".hold_budget: a budget in ms in (0, 1e7], or false");
    }
  }
  if (a.contains("tune_budget")) {
    const auto& b = a["tune_budget"];
    if (!b.is_number() || !(b.get<double>() > 0.0) || b.get<double>() > 1e7) {
      return make_error(at + ".tune_budget: a budget in ms in (0, 1e7]");
    }
    out.tune_budget = b.get<double>();
  }
  if (a.contains("refine_at_rest")) {
    if (!a["refine_at_rest"].is_boolean()) return make_error(at + ".refine_at_rest: true or false");
    out.refine_at_rest = a["refine_at_rest"].get<bool>();
  }
  if (a.contains("wall_plot")) {
    const auto& w = a["wall_plot"];
    const std::string wat = at + ".wall_plot";
    if (!w.is_object()) return make_error(wat + ": expected {\"on\", \"rect\", \"opacity\", \"shown\"}");
    GuiAction::WallPlot wp;
    for (const auto& [key, value] : w.items()) {
      if (key == "on") {
        if (!value.is_array()) return make_error(wat + ".on: must be an array of node ids");
        wp.on.emplace();
        for (const auto& id : value) {
          if (!id.is_string()) return make_error(wat + ".on: must be an array of node ids");
          wp.on->push_back(id.get<std::string>());
        }
      } else if (key == "rect") {
        if (!value.is_array() || value.size() != 4 ||
            !std::all_of(value.begin(), value.end(), [](const nlohmann::json& v) { return v.is_number_integer(); }) ||
            value[2].get<std::int64_t>() < 16 || value[3].get<std::int64_t>() < 16 ||
            value[2].get<std::int64_t>() > 65536 || value[3].get<std::int64_t>() > 65536) {
          return make_error(wat + ".rect: must be [x, y, width, height] in wall pixels (width and height 16..65536)");
        }
        wp.rect = std::array<std::int64_t, 4>{value[0].get<std::int64_t>(), value[1].get<std::int64_t>(),
                                              value[2].get<std::int64_t>(), value[3].get<std::int64_t>()};
      } else if (key == "opacity") {
        if (!value.is_number() || !(value.get<double>() >= 0.0 && value.get<double>() <= 1.0)) {
          return make_error(wat + ".opacity: must be a number in [0, 1]");
        }
        wp.opacity = value.get<double>();
      } else if (key == "shown") {
        if (!value.is_boolean()) return make_error(wat + ".shown: must be true or false");
        wp.shown = value.get<bool>();
      } else {
        return make_error(wat + ": unknown key '" + key + "'");
      }
    }
    out.wall_plot = std::move(wp);
  }
  if (a.contains("node_bands")) {
    auto b = bool_at(a, "node_bands", at);
    if (!b) return b.error();
    out.node_bands = *b;
  }
  if (a.contains("refinement_passes")) {
    auto b = bool_at(a, "refinement_passes", at);
    if (!b) return b.error();
    out.refinement_passes = *b;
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
                            std::pair{"bookmark", &out.bookmark}, std::pair{"recall", &out.recall},
                            std::pair{"export_tf", &out.export_tf},
                            std::pair{"export_tf_paraview", &out.export_tf_paraview}}) {
    if (!a.contains(key)) continue;
    auto s = string_at(a, key, at);
    if (!s) return s.error();
    if (s->empty()) return make_error(at + "." + key + ": must not be empty");
    *field = *s;
  }
  if (a.contains("tf_points")) {
    auto tf = transfer_function_from_json({{"points", a["tf_points"]}}, at + ".tf_points");
    if (!tf) return tf.error();
    out.tf_points = tf->points;
  }
  if (a.contains("tf_point")) {
    auto edit = tf_point_edit(a["tf_point"], at + ".tf_point");
    if (!edit) return edit.error();
    out.tf_point = *edit;
  }
  for (auto [key, field] : {std::pair{"tf_undo", &out.tf_undo}, std::pair{"tf_redo", &out.tf_redo}}) {
    if (!a.contains(key)) continue;
    if (!a[key].is_number_unsigned() || a[key].get<std::uint64_t>() < 1 || a[key].get<std::uint64_t>() > 256) {
      return make_error(at + "." + key + ": expected a number of steps, 1..256");
    }
    *field = a[key].get<unsigned>();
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
