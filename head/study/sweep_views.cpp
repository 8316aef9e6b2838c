#include "head/study/sweep_views.hpp"

#include <algorithm>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "common/strict_json.hpp"
#include "common/text_values.hpp"
#include "common/volume_io.hpp"
#include "common/wall_config.hpp"

namespace voltune::sweep {

namespace {


Result<std::uint32_t> count_field(const nlohmann::json& j, const char* key, std::uint32_t fallback,
                                  const std::string& what) {
  if (!j.contains(key)) return fallback;
  const auto& v = j[key];
  if (!v.is_number_integer() || v.get<std::int64_t>() < 1 || v.get<std::int64_t>() > 1000) {
    return make_error(what + "." + key + ": must be a whole number in 1..1000");
  }
  return v.get<std::uint32_t>();
}

}  // namespace

Result<ViewsConfig> views_config_from_json(const nlohmann::json& j, const std::string& what) {
  if (!j.is_object()) return make_error(what + ": a views file is a JSON object");
  if (const std::string kind = json_file_kind(j); !kind.empty() && kind != "a views file") {
    return make_error(what + ": this is " + kind + ", not a views file (a volume and \"views\": docs/study.md)");
  }
  if (auto s = check_known_keys(j, {"volume", "transfer_function", "views", "params", "reference_params",
                               "frames_per_setting", "reference_frames", "description"},
                          what);
      !s) {
    return s.error();
  }
  ViewsConfig c;
  if (!j.contains("volume") || !j["volume"].is_string() || j["volume"].get<std::string>().empty()) {
    return make_error(what + ".volume: required, a volume spec or file");
  }
  c.volume = j["volume"].get<std::string>();
  if (j.contains("transfer_function")) {
    if (!j["transfer_function"].is_string() || j["transfer_function"].get<std::string>().empty()) {
      return make_error(what + ".transfer_function: must be a preset name or a file");
    }
    c.transfer_function_text = j["transfer_function"].get<std::string>();
  } else {
    c.transfer_function_text = default_preset_for(c.volume);
  }
  auto tf = load_transfer_function(c.transfer_function_text);
  if (!tf) return make_error(what + ".transfer_function: " + tf.error().message);
  c.transfer_function = *tf;

  if (!j.contains("views") || !j["views"].is_array() || j["views"].empty()) {
    return make_error(what + ".views: required, a non-empty array of {\"name\", \"camera\"}");
  }
  for (std::size_t i = 0; i < j["views"].size(); ++i) {
    const auto& v = j["views"][i];
    const std::string at = what + ".views[" + std::to_string(i) + "]";
    if (!v.is_object()) return make_error(at + ": must be an object {\"name\", \"camera\"}");
    if (auto s = check_known_keys(v, {"name", "camera"}, at); !s) return s.error();
    if (!v.contains("name") || !v["name"].is_string() || v["name"].get<std::string>().empty() ||
        v["name"].get<std::string>().size() > 64) {
      return make_error(at + ".name: required, 1..64 characters");
    }
    ViewSpec view;
    view.name = v["name"].get<std::string>();
    if (view.name.find_first_of(",\"\n\r|") != std::string::npos) {
      return make_error(at + ".name: must not contain , \" | or line breaks (it is a CSV and Markdown cell)");
    }
    for (const auto& seen : c.views) {
      if (seen.name == view.name) return make_error(at + ".name: '" + view.name + "' is already a view's name");
    }
    if (!v.contains("camera") || !v["camera"].is_string()) {
      return make_error(at + ".camera: required, orbit:AZ,EL[,DIST]");
    }
    view.camera_text = v["camera"].get<std::string>();
    auto orbit = parse_orbit(view.camera_text, at + ".camera");
    if (!orbit) return orbit.error();
    view.orbit = *orbit;
    c.views.push_back(std::move(view));
  }
  auto params = apply_params(RenderParams{}, j.value("params", nlohmann::json::object()), what + ".params");
  if (!params) return params.error();
  c.params = *params;
  auto ref = apply_params(reference_params(c.params), j.value("reference_params", nlohmann::json::object()),
                          what + ".reference_params");
  if (!ref) return ref.error();
  c.reference_params = *ref;
  auto fps = count_field(j, "frames_per_setting", 3, what);
  if (!fps) return fps.error();
  c.frames_per_setting = *fps;
  auto rf = count_field(j, "reference_frames", c.frames_per_setting, what);
  if (!rf) return rf.error();
  c.reference_frames = *rf;
  return c;
}

Result<ViewsConfig> load_views_config(const std::string& path) {
  if (path_missing(path)) return make_error("cannot open views file '" + path + "': no such file");
  auto j = read_json_file(path);  // directories, duplicate keys, deep nesting: errors
  if (!j) return j.error();
  auto c = views_config_from_json(*j, path);
  if (!c) return c.error();
  // A volume file is named relative to the views file (as a wall file's
  // data_dirs are), and kept in the one form the records carry: absolute,
  // normalised. So the shipped views work from any folder, and a sweep's
  // records match its views.
  if (!is_procedural_spec(c->volume)) {
    std::filesystem::path v(c->volume);
    std::error_code ec;
    if (v.is_relative()) v = std::filesystem::absolute(std::filesystem::path(path), ec).parent_path() / v;
    c->volume = v.lexically_normal().string();
  }
  return c;
}

Result<Box> volume_box(const std::string& spec) {
  const auto colon = spec.find(':');
  if (colon != std::string::npos) {
    const std::string kind = spec.substr(0, colon);
    const std::string args = spec.substr(colon + 1);
    if (kind == "jet") {
      if (auto d = parse_uints(args, 'x', 3, spec)) {
        return centred_box(glm::dvec3((*d)[0], (*d)[1], (*d)[2]));
      }
    } else if (kind == "ml" || kind == "sphere") {
      if (auto d = parse_uints(args, ',', 1, spec)) return centred_box(glm::dvec3((*d)[0]));
    }
  }
  auto volume = load_volume(spec);  // files, and procedural specs that did not parse (for the error)
  if (!volume) return volume.error();
  return centred_box(volume->extent());
}

}  // namespace voltune::sweep
