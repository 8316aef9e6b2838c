#pragma once
// Transfer functions in ParaView's JSON colour-map preset format (the files
// of ParaView's "Choose Preset" dialog, Import / Export): a JSON array of
// preset objects, each with "Name", "ColorSpace", "RGBPoints" (flat
// x, r, g, b, ...) and optionally "Points" (opacity: flat x, alpha,
// midpoint, sharpness, ...).
//
// Import reproduces what ParaView shows when it applies the preset to a
// volume's data range: the RGBPoints' [min x, max x] map linearly onto
// voltune's normalised value range [0, 1], and so do the Points' own
// [min x, max x] (ParaView rescales each function of a preset by its own
// range; presets ParaView exports keep both on the same range). Colour spaces
// other than RGB ("Diverging", "Lab", "HSV", "Step") and opacity segments with
// midpoint/sharpness other than 0.5/0 are resampled into voltune's
// piecewise-linear RGBA control points, within kParaViewResampleTolerance of
// the exact curve in every channel. docs/raycaster.md ("Transfer functions")
// lists the fields read and ignored.
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json_fwd.hpp>

#include "common/result.hpp"
#include "common/transfer_function.hpp"

namespace voltune {

// The most a resampled colour or opacity curve departs from the exact one, in
// every channel (units of [0, 1]), outside the 1e-9-wide ramps that stand for
// jumps (Step colour space, sharpness above 0.99, repeated positions).
inline constexpr double kParaViewResampleTolerance = 5e-4;

// True when `j` is shaped like a ParaView preset file (a JSON array), not
// voltune's own {"points": ...} object.
bool is_paraview_preset_json(const nlohmann::json& j);

enum class ParaViewColorSpace { RGB, HSV, Lab, Diverging, Step };

// One preset as ParaView evaluates it once applied: positions already mapped
// onto [0, 1], not yet resampled.
struct ParaViewPreset {
  struct ColorNode {
    double x = 0.0;
    glm::dvec3 rgb{0.0};
  };
  struct OpacityNode {
    double x = 0.0, alpha = 0.0, midpoint = 0.5, sharpness = 0.0;
  };
  std::string name;
  ParaViewColorSpace color_space = ParaViewColorSpace::RGB;  // when the preset names none
  bool hsv_wrap = false;          // ParaView's default when a preset has no HSVWrap
  std::vector<ColorNode> colors;  // at least 2, x from 0 to 1, never decreasing (two equal: a jump)
  std::vector<OpacityNode> opacities;  // the same; a 0 -> 1 ramp when the preset has no Points
  bool default_opacity = false;        // true when it had no Points

  // The exact curves (vtkColorTransferFunction / vtkPiecewiseFunction with
  // clamping on), for v in [0, 1].
  glm::dvec3 color(double v) const;
  double opacity(double v) const;
};

// Parses and checks the preset without resampling it (see below for `name`).
Result<ParaViewPreset> read_paraview_preset(const nlohmann::json& j, const std::string& what,
                                            std::optional<std::string_view> name = std::nullopt);
// voltune's piecewise-linear TF of the preset; `what` names it in errors.
Result<TransferFunction> resample_paraview_preset(const ParaViewPreset& preset, const std::string& what);

// Reads one preset of a parsed ParaView preset file: the first one, or the
// first whose "Name" equals `name` (exactly) when `name` is given. `what`
// names the file in errors ("tf.json: preset 'Cool to Warm': RGBPoints: ...").
Result<TransferFunction> transfer_function_from_paraview_json(const nlohmann::json& j, const std::string& what,
                                                              std::optional<std::string_view> name = std::nullopt);

struct ParaViewExportOptions {
  std::string name;  // the preset's "Name"; the TF's own name when empty
  // Positions in these data units (lo < hi, both finite): voltune's 0 is
  // written as lo and 1 as hi. Without it positions stay in [0, 1].
  std::optional<std::pair<double, double>> range;
};

// `tf` as a ParaView preset file: an array holding one preset with
// "ColorSpace" "RGB", "RGBPoints" and "Points" (midpoint 0.5, sharpness 0) at
// the TF's control points, plus points at 0 and 1 where the TF has none (it is
// constant beyond its ends; ParaView would stretch its first and last point
// onto the range), so importing the file gives the same TF back. Fails on an
// invalid TF or range.
Result<nlohmann::json> to_paraview_json(const TransferFunction& tf, const ParaViewExportOptions& options = {});

}  // namespace voltune
