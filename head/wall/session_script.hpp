#pragma once
// A batch session for `voltune-head run`: the scene, then steps of camera
// moves, parameter changes, reference captures and frames.
//
// {"volume": "jet:360x160x160", "transfer_function": "jet" | {"points": ...},
//  "camera": "orbit:30,20", "params": {...}, "reference_params": {...},
//  "preview_width": 540, "wall_image": {"width": 1080},
//  "steps": [{"name": "side", "camera": "orbit:0,10", "params": {"sampleDist": 1},
//             "capture_reference": true, "frames": 5},
//            {"name": "fly", "camera_path": ["orbit:0,10", "orbit:90,30"], "frames": 20},
//            {"name": "other TF", "transfer_function": "ct-bone", "frames": 3}]}
//
// `params` objects are partial: the keys given override the current values.
// `budget_ms` (top level, or a step's from that step on) turns the live
// frame-budget controller on (`controller`: voltune, vtk or dfr;
// `controller_toggles`: toggles the voltune controller may switch);
// `capture_reference: "every_frame"` captures the reference of every frame
// of the step (for MS-SSIM along a path). Unknown keys are errors, naming
// the field.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/camera.hpp"
#include "common/render_params.hpp"
#include "common/result.hpp"
#include "common/transfer_function.hpp"

namespace voltune {

struct OrbitSpec {
  double azimuth = 0, elevation = 0, distance = 1;
};

struct SessionStep {
  std::string name;
  std::vector<OrbitSpec> camera_path;  // 1 entry: a fixed camera; more: interpolated over the frames
  bool camera_given = false;
  nlohmann::json params_override;      // partial RenderParams (object, maybe empty)
  std::optional<TransferFunction> transfer_function;  // from this step on (a preset name or an object)
  bool capture_reference = false;      // of the step's first frame
  bool reference_every_frame = false;  // capture_reference: "every_frame"
  std::optional<double> budget_ms;     // from this step on
  std::optional<std::vector<std::string>> plot_on;  // from this step on ([]: the plot off the wall)
  std::uint32_t frames = 1;
};

// Where the plot goes on the wall (issue 16): x, y, width, height in wall
// pixels; none: the paper's 1760x1000 scaled to the wall, at the left.
struct PlotRectSpec {
  std::int32_t x = 0, y = 0;
  std::uint32_t width = 0, height = 0;
};

struct SessionScript {
  std::string volume;
  TransferFunction transfer_function;
  OrbitSpec camera;
  RenderParams params;
  RenderParams reference_params;
  std::uint32_t preview_width = 0;     // 0: no previews
  std::optional<std::uint32_t> wall_image_width;  // DIR/wall.png width (default: full wall)
  std::optional<double> budget_ms;     // the frame budget from the first step on (none: no controller)
  std::string controller = "voltune";  // one of kControllerNames (common/budget_controller.hpp)
  std::vector<std::string> controller_toggles;
  // Under a budget, frames whose camera, params and TF equal the frame
  // before's refine towards the reference (head/wall/run_control.hpp).
  bool refine_at_rest = false;
  std::vector<std::string> plot_on;        // node ids that draw the plot from the first step on
  std::optional<PlotRectSpec> plot_rect;
  double plot_opacity = 0.85;
  std::vector<SessionStep> steps;

  // Whether any step runs under a budget.
  bool controlled() const;
};

// A budget as scripts and flags take it: a number in (0, 1e7] ms.
Status check_budget_ms(double value, const std::string& what);
// One of voltune, vtk, dfr.
Status check_controller_name(const std::string& name, const std::string& what);

Result<SessionScript> load_session_script(const std::string& path);
Result<SessionScript> session_script_from_json(const nlohmann::json& j, const std::string& what);

// "orbit:AZ,EL[,DIST]".
Result<OrbitSpec> parse_orbit(std::string_view text, const std::string& what);
Camera camera_at(const OrbitSpec& orbit, const Box& box);
// Linear in azimuth, elevation and distance; t in [0, 1] over the path.
OrbitSpec interpolate(const std::vector<OrbitSpec>& path, double t);

}  // namespace voltune
