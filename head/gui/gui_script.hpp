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
// (a bookmark's name). Unknown keys are errors naming the action.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/result.hpp"
#include "head/wall/session_script.hpp"

namespace voltune::gui {

struct ScriptBrush {
  std::string axis;
  double t0 = 0.0, t1 = 1.0;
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
  std::optional<ScriptBrush> brush;
  bool clear_brushes = false;
  std::optional<std::string> export_csv, export_plot;
  std::optional<std::string> bookmark, recall;
};

// Actions sorted by frame (stable: same-frame actions keep file order).
Result<std::vector<GuiAction>> gui_script_from_json(const nlohmann::json& j, const std::string& what);
Result<std::vector<GuiAction>> load_gui_script(const std::string& path);

}  // namespace voltune::gui
