#pragma once
// The side panel's sections, each an ImGui function that shows its state
// and reports what the user asked for (the caller applies it).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/render_params.hpp"
#include "head/gui/bookmarks.hpp"
#include "head/gui/wall_link.hpp"
#include "head/pcp/model.hpp"

namespace voltune::gui {

// The knobs of the ray caster and the scene.
struct ParameterRequest {
  bool params_changed = false;
  bool capture_reference = false;
  bool clear_measurements = false;
};
ParameterRequest parameter_panel(RenderParams& params, const WallLink& link);

// Views of interest. Returns a pose to go to when one was recalled.
struct BookmarkPanelState {
  char name[64] = "";
  std::string path;    // where they are written on every change
  std::string status;  // last save error or confirmation
};
std::optional<CameraPose> bookmark_panel(Bookmarks& bookmarks, BookmarkPanelState& state, const CameraPose& current);

// Every node: live / lost / slow, device, the variant it runs, its times.
void node_panel(const WallLink& link);

// What the plot shows and how; the overlays on the preview.
struct ViewSettings {
  bool show_plot = true;
  float plot_alpha = 0.78f;     // background of the plot window
  bool tile_borders = true;
  bool blend_zones = false;
  bool node_colours = true;     // colour bars on the tiles (the plot's node colours)
  bool pause_wall = false;
};
struct PlotRequest {
  bool export_png = false;
  bool export_csv = false;
  bool clear_history = false;
};
PlotRequest plot_panel(pcp::PcpModel& model, ViewSettings& view);

// The brushed frames, newest first, with their parameters; returns the one
// the user wants to go back to.
std::optional<pcp::SelectedFrame> selection_panel(const std::vector<pcp::SelectedFrame>& selected, bool brushing);

}  // namespace voltune::gui
