#pragma once
// VIEWS.json: the scene and the views of interest of a sweep or a tuning run.
//
// {"volume": "jet:720x320x320", "transfer_function": "jet",
//  "views": [{"name": "side", "camera": "orbit:0,5,0.5"},
//            {"name": "oblique", "camera": "orbit:60,30,0.5"}],
//  "params": {...partial, the settings' other fields},
//  "reference_params": {...partial, over reference_params(params)},
//  "frames_per_setting": 3, "reference_frames": 3, "description": "..."}
//
// Strict: unknown keys, wrong types and out-of-range values are errors that
// name the field (VIEWS.json:views[1].camera: ...).
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "common/camera.hpp"
#include "common/render_params.hpp"
#include "common/result.hpp"
#include "common/transfer_function.hpp"
#include "head/wall/session_script.hpp"

namespace voltune::sweep {

struct ViewSpec {
  std::string name;
  std::string camera_text;  // as given, "orbit:AZ,EL[,DIST]"
  OrbitSpec orbit;
};

struct ViewsConfig {
  std::string volume;
  std::string transfer_function_text;  // preset name or file, as given (or the default preset)
  TransferFunction transfer_function;
  std::vector<ViewSpec> views;         // at least one, unique names
  RenderParams params;                 // fields the grid does not set
  RenderParams reference_params;
  std::uint32_t frames_per_setting = 3;  // 1..1000
  std::uint32_t reference_frames = 3;    // 1..1000, default frames_per_setting
};

Result<ViewsConfig> views_config_from_json(const nlohmann::json& j, const std::string& what);
Result<ViewsConfig> load_views_config(const std::string& path);

// The box of the volume without generating procedural volumes (ml:N,
// sphere:N, jet:WxHxD have spacing 1); files are loaded.
Result<Box> volume_box(const std::string& volume_spec);

}  // namespace voltune::sweep
