#pragma once
// The side panel's "Plot on the wall" section (issue 16): which nodes draw
// the plot over their tiles, where (wall pixels), how opaque, shown or not.
// Starts from --plot-on / --plot-rect / --plot-opacity; every change is sent
// with the next wall frame.
#include <string>
#include <vector>

#include "common/wall_config.hpp"
#include "head/pcp/overlay_geometry.hpp"

namespace voltune::gui {

struct WallPlotControl {
  std::vector<std::string> nodes;  // ids, in the wall's order
  pcp::OverlayPlacement placement;
  bool shown = true;
  bool changed = true;  // something to send
};

// Draws the section's widgets (inside an open side-panel window); sets
// control.changed when the user changed something.
void wall_plot_panel(WallPlotControl& control, const WallConfig& wall);

}  // namespace voltune::gui
