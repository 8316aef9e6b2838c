#pragma once
// `voltune-head gui`: the head's window. The wall preview and the live
// parallel coordinates of the frames the wall just rendered, both
// interactive; camera and parameter changes go to the wall at the pace it
// can take. Everything on screen and every key in docs/gui.md.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/param_flags.hpp"
#include "common/wall_config.hpp"
#include "head/pcp/overlay_geometry.hpp"
#include "head/pcp/synthetic.hpp"

namespace voltune::gui {

struct GuiOptions {
  std::string wall;                // wall file; with --demo default configs/local-5x1.json
  bool demo = false;               // start the wall's display daemons on this machine
  std::string volume;              // default: the demo's jet (jet:360x160x160)
  std::string tf;                  // preset or file; default: the volume's preset
  std::string camera = "orbit:20,15,0.5";
  std::string params = "{}";       // partial RenderParams (JSON)
  ParamFlags param_flags;          // the table's flags, applied after --params
  std::uint64_t frames = 0;        // > 0: exit after this many full wall frames
  std::string screenshot;          // with --frames: PNG of the last GUI frame
  std::string script;              // GUI script (head/gui/gui_script.hpp)
  std::string size = "1280x720";   // window size
  std::string out_dir = "out/gui"; // exports, daemon logs of --demo
  std::string bookmarks = "out/bookmarks.json";
  std::size_t history = 20;        // frames per node in the plot
  double join_timeout_s = 120.0;   // --frames: every node must have joined by then
  double timeout_s = 300.0;        // --frames: give up after this long
  double max_fps = 60.0;           // the GUI sleeps the rest of a frame
  bool no_vsync = false;
  bool validate = false;
  std::optional<std::string> device;
  bool quit_nodes = false;         // tell the daemons to exit when the window closes (always with --demo)
  bool insecure = false;           // a wall beyond loopback without CURVE keys (shown in the window)
  std::string stats;               // write the timing figures as JSON here
  // --synthetic N: N simulated nodes in this process instead of a wall file
  // (head/gui/synthetic_wall.hpp); --synthetic-rows R first fills the plot
  // with R rows of an earlier synthetic session (a long session's records).
  std::size_t synthetic = 0;
  std::uint64_t synthetic_seed = 1;
  std::optional<std::size_t> synthetic_slow;
  std::size_t synthetic_rows = 0;
  std::vector<std::string> plot_on;  // node ids that draw the plot over their tiles (issue 16)
  std::string plot_rect;             // X,Y,W,H in wall pixels; default the paper's 1760x1000 scaled, at the left
  double plot_opacity = 0.85;
  std::string density = "auto";    // the plot's density mode: auto | on | off
  std::size_t density_above = 1000;  // auto: density above this many lines
};

CLI::App* add_gui_command(CLI::App& app, GuiOptions& options);
// The synthetic wall the options ask for.
pcp::SyntheticSpec synthetic_spec(const GuiOptions& options);
// --plot-rect / --plot-opacity on this wall (the default rectangle when empty).
Result<pcp::OverlayPlacement> wall_plot_placement(const std::string& rect, double opacity, const WallConfig& wall);
int run_gui_command(const GuiOptions& options);

// Whether a window can be opened here (DISPLAY or WAYLAND_DISPLAY is set).
bool display_available();

}  // namespace voltune::gui
