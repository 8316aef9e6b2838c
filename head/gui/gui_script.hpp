#pragma once
// What `voltune-head gui --script FILE` does by itself, for tests and
// recorded demos: a JSON list of actions, each run once the wall has
// completed `frame` frames (0: before the first one):
//   [{"frame": 0, "params": {"sampleDist": 1, "imageFactor": 2}},
//    {"frame": 2, "camera": "orbit:40,20,0.6", "capture_reference": true},
//    {"frame": 4, "brush": {"axis": "time_ms", "range": [0.2, 0.8]}, "aggregation": "global",
//     "colour": "chronological", "export_csv": "out/sel.csv", "export_plot": "out/plot.png"}]
// Keys: frame (required), camera ("orbit:AZ,EL[,DIST]"), params (partial, as
// in session scripts), tf (a preset), capture_reference, clear, history
// (frames per node), aggregation ("node" | "global"), colour ("node" |
// "chronological"), brush ({axis: a record key as in the plot, range: [t0,
// t1] along the axis, 0 = bottom, 1 = top}), clear_brushes, export_csv,
// export_plot, bookmark (save the current view under a name), recall
// (a bookmark's name), density ("auto" | "on" | "off"), node_bands (true |
// false), refinement_passes (true | false: draw the refinement passes at
// rest, apart from the user's frames; hidden by default). Unknown keys are
// errors naming the action.
// Transfer-function editor (head/gui/tf_editor_model.hpp), applied in this
// order within an action: tf (a preset or file, loaded into the editor),
// tf_points (all points: [[v, r, g, b, a], ...], valid), tf_point (one edit:
// {"add": [v, r, g, b, a]}, {"move": [index, v, alpha]}, {"delete": index},
// {"colour": [index, r, g, b]}), tf_undo / tf_redo (steps), then
// export_tf (voltune JSON of the head's TF, with its name) and
// export_tf_paraview (a ParaView preset file).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <glm/vec3.hpp>

#include "common/result.hpp"
#include "common/transfer_function.hpp"
#include "head/wall/session_script.hpp"

namespace voltune::gui {

struct ScriptBrush {
  std::string axis;
  double t0 = 0.0, t1 = 1.0;
};

struct TfPointEdit {
  enum class Kind { Add, Move, Delete, Colour } kind = Kind::Add;
  std::size_t index = 0;            // move, delete, colour
  double value = 0.0, alpha = 0.0;  // add, move
  glm::dvec3 rgb{0.0};              // add, colour
};

struct GuiAction {
  std::uint64_t frame = 0;
  std::optional<OrbitSpec> camera;
  nlohmann::json params = nlohmann::json::object();  // partial RenderParams
  std::optional<std::string> tf;
  bool capture_reference = false;
  bool clear = false;
  std::optional<std::size_t> history;
  std::optional<std::string> aggregation, colour;
  std::optional<std::string> density;  // "auto" | "on" | "off" (the plot's density mode)
  std::optional<bool> node_bands;      // the wall's and the outlier nodes' bands
  std::optional<bool> refinement_passes;  // the plot draws refinement passes at rest
  // wall_plot: {"on": [ids], "rect": [x, y, w, h], "opacity": a, "shown": b}, each optional.
  struct WallPlot {
    std::optional<std::vector<std::string>> on;
    std::optional<std::array<std::int64_t, 4>> rect;
    std::optional<double> opacity;
    std::optional<bool> shown;
  };
  std::optional<WallPlot> wall_plot;
  // hold_budget: a budget in ms (the controller holds it), or false (0 here): the user's parameters.
  std::optional<std::optional<double>> hold_budget;
  std::optional<bool> refine_at_rest;  // while a budget is held: refine at rest (on by default)
  std::optional<double> tune_budget;    // "tune to budget" with this budget (ms)
  std::optional<ScriptBrush> brush;
  bool clear_brushes = false;
  std::optional<std::string> export_csv, export_plot;
  std::optional<std::string> bookmark, recall;
  std::optional<std::vector<TfPoint>> tf_points;
  std::optional<TfPointEdit> tf_point;
  unsigned tf_undo = 0, tf_redo = 0;
  std::optional<std::string> export_tf, export_tf_paraview;
};

// Actions sorted by frame (stable: same-frame actions keep file order).
Result<std::vector<GuiAction>> gui_script_from_json(const nlohmann::json& j, const std::string& what);
Result<std::vector<GuiAction>> load_gui_script(const std::string& path);

}  // namespace voltune::gui
