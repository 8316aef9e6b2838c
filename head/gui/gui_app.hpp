#pragma once
// The head's window loop (voltune-head gui): camera input, the side panel,
// the plot over the wall preview, the wall link, exports and the timing
// figures, one GUI frame at a time. gui_command.cpp parses the options,
// starts the daemons of --demo and opens the window; this runs it.
#include <string>
#include <vector>

#include "common/camera.hpp"
#include "common/protocol.hpp"
#include "common/render_params.hpp"
#include "common/wall_config.hpp"
#include "common/gpu/window.hpp"
#include "head/gui/bookmarks.hpp"
#include "head/gui/camera_control.hpp"
#include "head/gui/gui_command.hpp"
#include "head/gui/gui_renderer.hpp"
#include "head/gui/gui_script.hpp"
#include "head/gui/tf_editor_model.hpp"
#include "head/wall/local_wall.hpp"

struct GLFWwindow;

namespace voltune::gui {

struct GuiAppSetup {
  const GuiOptions& options;
  const WallConfig& wall;
  Box box;            // the volume's box (camera placement)
  CameraPose home;    // the start view
  RenderParams params;
  std::string tf_name;
  Histogram histogram;  // of the volume's normalised values; empty: the head could not read it
  std::vector<GuiAction> script;
  Bookmarks bookmarks;
  LocalWall* daemons = nullptr;  // those --demo started (watched for ends), else none
};

// Key presses are queued (ImGui 1.86 samples key state once per frame, so a
// shorter tap would be lost) and Ctrl-C / SIGTERM close the window like its
// close button. Call before ImGui's GLFW backend installs its callbacks.
void install_input_hooks(GLFWwindow* window);

// Runs the window until it closes (or --frames is reached); the exit code.
int run_gui_app(GuiAppSetup setup, Window& window, GuiRenderer& renderer, const protocol::State& initial);

}  // namespace voltune::gui
