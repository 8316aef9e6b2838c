#pragma once
// The transfer-function editor's ImGui drawing (its model, with the edits,
// undo and hit testing, is tf_editor_model.hpp): the histogram in log scale
// under the opacity curve, the control points in their colours over a strip
// of the TF's colours, the selected point's colour, value and opacity,
// presets, a file to load, undo / redo, exports.
//   canvas: left click on empty space adds a point (and drags it), left drag
//   moves a point, right click deletes it; Delete / Backspace deletes the
//   selected point, Ctrl+Z undo, Ctrl+Y or Ctrl+Shift+Z redo (gui_app.cpp).
#include <optional>
#include <string>

#include "head/gui/tf_editor_model.hpp"

namespace voltune::gui {

struct TfEditorPanelState {
  std::optional<std::size_t> dragging;  // the point a left drag moves
  char file[512] = "";                  // the path typed to load
  std::string status;                   // last load / export message
};

struct TfEditorRequest {
  bool export_voltune = false;   // voltune JSON (TransferFunction::to_json)
  bool export_paraview = false;  // a ParaView preset file (to_paraview_json)
};

// `histogram` may be empty (the head could not read the volume): "no histogram".
TfEditorRequest tf_editor_panel(TfEditorModel& model, const Histogram& histogram, TfEditorPanelState& state);

}  // namespace voltune::gui
