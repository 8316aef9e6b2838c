#include "head/wall/session_script.hpp"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "common/budget_controller.hpp"
#include "common/strict_json.hpp"
#include "common/text_values.hpp"

namespace voltune {

Result<OrbitSpec> parse_orbit(std::string_view text, const std::string& what) {
  if (!text.starts_with("orbit:")) return make_error(what + ": expected orbit:AZ,EL[,DIST], got '" + std::string(text) + "'");
  const std::string_view rest = text.substr(6);
  const std::size_t commas = static_cast<std::size_t>(std::count(rest.begin(), rest.end(), ','));
  auto v = parse_doubles(rest, ',', commas + 1, what);
  if (!v || (v->size() != 2 && v->size() != 3)) {
    return make_error(what + ": expected orbit:AZ,EL[,DIST], got '" + std::string(text) + "'");
  }
  OrbitSpec o{(*v)[0], (*v)[1], v->size() == 3 ? (*v)[2] : 1.0};
  if (!(o.distance > 0.0)) return make_error(what + ": DIST must be > 0");
  return o;
}

Camera camera_at(const OrbitSpec& o, const Box& box) { return orbit_camera(box, o.azimuth, o.elevation, o.distance); }

OrbitSpec interpolate(const std::vector<OrbitSpec>& path, double t) {
  if (path.size() == 1) return path.front();
  const double x = std::clamp(t, 0.0, 1.0) * static_cast<double>(path.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(x), path.size() - 2);
  const double f = x - static_cast<double>(i);
  const auto lerp = [f](double a, double b) { return a + (b - a) * f; };
  return {lerp(path[i].azimuth, path[i + 1].azimuth), lerp(path[i].elevation, path[i + 1].elevation),
          lerp(path[i].distance, path[i + 1].distance)};
}

namespace {

Result<std::vector<OrbitSpec>> read_path(const nlohmann::json& v, const std::string& what) {
  std::vector<OrbitSpec> path;
  if (!v.is_array() || v.size() < 2) return make_error(what + ": must be an array of at least 2 orbit specs");
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string at = what + "[" + std::to_string(i) + "]";
    if (!v[i].is_string()) return make_error(at + ": must be a string orbit:AZ,EL[,DIST]");
    auto o = parse_orbit(v[i].get<std::string>(), at);
    if (!o) return o.error();
    path.push_back(*o);
  }
  return path;
}


Result<double> read_budget(const nlohmann::json& v, const std::string& what) {
  if (!v.is_number()) return make_error(what + ": must be a number of milliseconds");
  const double b = v.get<double>();
  if (auto s = check_budget_ms(b, what); !s) return s.error();
  return b;
}

Status read_controller(const nlohmann::json& j, SessionScript& script, const std::string& what) {
  if (j.contains("controller")) {
    if (!j["controller"].is_string()) return make_error(what + ".controller: must be a string (voltune, vtk or dfr)");
    script.controller = j["controller"].get<std::string>();
    if (auto s = check_controller_name(script.controller, what + ".controller"); !s) return s;
  }
  if (j.contains("refine_at_rest")) {
    if (!j["refine_at_rest"].is_boolean()) return make_error(what + ".refine_at_rest: must be true or false");
    script.refine_at_rest = j["refine_at_rest"].get<bool>();
  }
  if (j.contains("controller_toggles")) {
    const auto& t = j["controller_toggles"];
    if (!t.is_array()) return make_error(what + ".controller_toggles: must be an array of toggle names");
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::string at = what + ".controller_toggles[" + std::to_string(i) + "]";
      const ParamRow* row = t[i].is_string() ? find_param(t[i].get<std::string>()) : nullptr;
      if (row == nullptr || row->sweep != SweepUse::Toggle || row->toggle_name() != t[i].get<std::string>()) {
        std::string known;
        for (const auto& r : render_param_table()) {
          if (r.sweep == SweepUse::Toggle) known += (known.empty() ? "" : ", ") + std::string(r.toggle_name());
        }
        return make_error(at + ": not a toggle (known: " + known + ")");
      }
      script.controller_toggles.push_back(t[i].get<std::string>());
    }
    if (script.controller_toggles.size() > 6) return make_error(what + ".controller_toggles: at most 6");
  }
  return ok_status();
}

}  // namespace

bool SessionScript::controlled() const {
  if (budget_ms) return true;
  return std::any_of(steps.begin(), steps.end(), [](const SessionStep& s) { return s.budget_ms.has_value(); });
}

Status check_budget_ms(double value, const std::string& what) {
  if (!std::isfinite(value) || !(value > 0.0) || value > 1e7) {
    return make_error(what + ": must be a number of milliseconds in (0, 1e7], got " + std::to_string(value));
  }
  return ok_status();
}

namespace {

// plot_on: node ids (checked against the wall by `run`, which knows it).
Result<std::vector<std::string>> read_plot_on(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array() || j.size() > 4096) return make_error(what + ": must be an array of node ids");
  std::vector<std::string> ids;
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_string() || j[i].get_ref<const std::string&>().empty()) {
      return make_error(what + "[" + std::to_string(i) + "]: must be a node id");
    }
    ids.push_back(j[i].get<std::string>());
  }
  return ids;
}

Result<PlotRectSpec> read_plot_rect(const nlohmann::json& j, const std::string& what) {
  const auto whole = [](const nlohmann::json& v, double lo, double hi) {
    return v.is_number_integer() && v.get<double>() >= lo && v.get<double>() <= hi;
  };
  if (!j.is_array() || j.size() != 4 || !whole(j[0], -(1 << 20), 1 << 20) || !whole(j[1], -(1 << 20), 1 << 20) ||
      !whole(j[2], 1, 65536) || !whole(j[3], 1, 65536)) {
    return make_error(what + ": must be [x, y, width, height] in wall pixels (width and height 1..65536)");
  }
  return PlotRectSpec{j[0].get<std::int32_t>(), j[1].get<std::int32_t>(), j[2].get<std::uint32_t>(),
                      j[3].get<std::uint32_t>()};
}

Status read_plot(const nlohmann::json& j, SessionScript& script, const std::string& what) {
  if (j.contains("plot_on")) {
    auto ids = read_plot_on(j["plot_on"], what + ".plot_on");
    if (!ids) return ids.error();
    script.plot_on = *ids;
  }
  if (j.contains("plot_rect")) {
    auto r = read_plot_rect(j["plot_rect"], what + ".plot_rect");
    if (!r) return r.error();
    script.plot_rect = *r;
  }
  if (j.contains("plot_opacity")) {
    const auto& o = j["plot_opacity"];
    if (!o.is_number() || !(o.get<double>() >= 0.0 && o.get<double>() <= 1.0)) {
      return make_error(what + ".plot_opacity: must be a number in [0, 1]");
    }
    script.plot_opacity = o.get<double>();
  }
  return ok_status();
}

}  // namespace

Status check_controller_name(const std::string& name, const std::string& what) {
  if (parse_controller_kind(name)) return ok_status();
  return make_error(what + ": '" + name + "' is not a controller (voltune, vtk, dfr)");
}

Result<SessionScript> session_script_from_json(const nlohmann::json& j, const std::string& what) {
  if (!j.is_object()) return make_error(what + ": a session script is a JSON object");
  if (const std::string kind = json_file_kind(j); !kind.empty() && kind != "a session script") {
    return make_error(what + ": this is " + kind + ", not a session script (a volume, a camera and \"steps\": "
                      "docs/wall.md, session scripts)");
  }
  if (auto s = check_known_keys(j, {"volume", "transfer_function", "camera", "params", "reference_params",
                               "preview_width", "wall_image", "steps", "description", "budget_ms", "controller",
                               "controller_toggles", "refine_at_rest", "plot_on", "plot_rect", "plot_opacity"}, what); !s) {
    return s.error();
  }
  if (j.contains("description") && !j["description"].is_string()) {
    return make_error(what + ".description: must be a string");
  }
  SessionScript script;
  if (!j.contains("volume") || !j["volume"].is_string() || j["volume"].get<std::string>().empty()) {
    return make_error(what + ".volume: required, a volume spec or file");
  }
  script.volume = j["volume"].get<std::string>();
  const auto tf_json = j.value("transfer_function", nlohmann::json(default_preset_for(script.volume)));
  auto tf = tf_json.is_string() ? load_transfer_function(tf_json.get<std::string>())
                                : transfer_function_from_json(tf_json, what + ".transfer_function");
  if (!tf) return tf.error();
  script.transfer_function = *tf;
  if (j.contains("camera")) {
    if (!j["camera"].is_string()) return make_error(what + ".camera: must be orbit:AZ,EL[,DIST]");
    auto c = parse_orbit(j["camera"].get<std::string>(), what + ".camera");
    if (!c) return c.error();
    script.camera = *c;
  } else {
    script.camera = {30, 20, 1};
  }
  auto params = apply_params(RenderParams{}, j.value("params", nlohmann::json::object()), what + ".params");
  if (!params) return params.error();
  script.params = *params;
  auto ref = apply_params(reference_params(script.params), j.value("reference_params", nlohmann::json::object()),
                          what + ".reference_params");
  if (!ref) return ref.error();
  script.reference_params = *ref;
  if (j.contains("preview_width")) {
    if (!j["preview_width"].is_number_unsigned() || j["preview_width"].get<std::uint64_t>() > 8192) {
      return make_error(what + ".preview_width: must be a whole number in 0..8192");
    }
    script.preview_width = j["preview_width"].get<std::uint32_t>();
  }
  if (j.contains("wall_image")) {
    const auto& w = j["wall_image"];
    if (!w.is_object() || !w.contains("width") || !w["width"].is_number_unsigned() ||
        w["width"].get<std::uint64_t>() == 0 || w["width"].get<std::uint64_t>() > 65536) {
      return make_error(what + ".wall_image: must be {\"width\": 1..65536}");
    }
    script.wall_image_width = w["width"].get<std::uint32_t>();
  }
  if (j.contains("budget_ms")) {
    auto b = read_budget(j["budget_ms"], what + ".budget_ms");
    if (!b) return b.error();
    script.budget_ms = *b;
  }
  if (auto c = read_controller(j, script, what); !c) return c.error();
  if (auto p = read_plot(j, script, what); !p) return p.error();
  if (!j.contains("steps") || !j["steps"].is_array() || j["steps"].empty()) {
    return make_error(what + ".steps: required, a non-empty array");
  }
  for (std::size_t i = 0; i < j["steps"].size(); ++i) {
    const auto& s = j["steps"][i];
    const std::string at = what + ".steps[" + std::to_string(i) + "]";
    if (!s.is_object()) return make_error(at + ": must be an object");
    if (auto k = check_known_keys(s, {"name", "camera", "camera_path", "params", "transfer_function", "capture_reference",
                                "frames", "budget_ms", "plot_on"}, at);
        !k) {
      return k.error();
    }
    SessionStep step;
    step.name = "step " + std::to_string(i + 1);
    if (s.contains("name")) {
      // s.value("name", ...) would throw a type_error for a number or null.
      const auto& name = s["name"];
      if (!name.is_string() || name.get_ref<const std::string&>().empty() ||
          name.get_ref<const std::string&>().size() > 256) {
        return make_error(at + ".name: must be a string of 1..256 bytes");
      }
      step.name = name.get<std::string>();
    }
    if (s.contains("camera") && s.contains("camera_path")) return make_error(at + ": camera and camera_path exclude each other");
    if (s.contains("camera")) {
      if (!s["camera"].is_string()) return make_error(at + ".camera: must be orbit:AZ,EL[,DIST]");
      auto c = parse_orbit(s["camera"].get<std::string>(), at + ".camera");
      if (!c) return c.error();
      step.camera_path = {*c};
      step.camera_given = true;
    } else if (s.contains("camera_path")) {
      auto p = read_path(s["camera_path"], at + ".camera_path");
      if (!p) return p.error();
      step.camera_path = *p;
      step.camera_given = true;
    }
    if (s.contains("transfer_function")) {
      const auto& t = s["transfer_function"];
      auto step_tf = t.is_string() ? load_transfer_function(t.get<std::string>())
                                   : transfer_function_from_json(t, at + ".transfer_function");
      if (!step_tf) return make_error(at + ".transfer_function: " + step_tf.error().message);
      step.transfer_function = *step_tf;
    }
    step.params_override = s.value("params", nlohmann::json::object());
    if (!step.params_override.is_object()) return make_error(at + ".params: must be an object");
    if (s.contains("capture_reference")) {
      const auto& c = s["capture_reference"];
      if (c.is_string() && c.get<std::string>() == "every_frame") {
        step.capture_reference = step.reference_every_frame = true;
      } else if (c.is_boolean()) {
        step.capture_reference = c.get<bool>();
      } else {
        return make_error(at + ".capture_reference: must be true, false or \"every_frame\"");
      }
    }
    if (s.contains("budget_ms")) {
      auto b = read_budget(s["budget_ms"], at + ".budget_ms");
      if (!b) return b.error();
      step.budget_ms = *b;
    }
    if (s.contains("plot_on")) {
      auto ids = read_plot_on(s["plot_on"], at + ".plot_on");
      if (!ids) return ids.error();
      step.plot_on = *ids;
    }
    if (s.contains("frames")) {
      if (!s["frames"].is_number_unsigned() || s["frames"].get<std::uint64_t>() == 0 ||
          s["frames"].get<std::uint64_t>() > 1'000'000) {
        return make_error(at + ".frames: must be a whole number in 1..1000000");
      }
      step.frames = s["frames"].get<std::uint32_t>();
    }
    script.steps.push_back(std::move(step));
  }
  // Every step's params as run_command will apply them (cumulatively, in
  // order), so a bad value in step 7 is an error now, not after six steps
  // have run on the wall.
  RenderParams current = script.params;
  for (std::size_t i = 0; i < script.steps.size(); ++i) {
    auto p = apply_params(current, script.steps[i].params_override, what + ".steps[" + std::to_string(i) + "].params");
    if (!p) return p.error();
    current = *p;
  }
  return script;
}

Result<SessionScript> load_session_script(const std::string& path) {
  if (path_missing(path)) return make_error("cannot open session script '" + path + "': no such file");
  auto j = read_json_file(path);  // directories, duplicate keys, deep nesting: errors
  if (!j) return j.error();
  return session_script_from_json(*j, path);
}

}  // namespace voltune
