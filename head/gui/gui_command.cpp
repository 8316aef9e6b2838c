#include "head/gui/gui_command.hpp"

#include <signal.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/transfer_function.hpp"
#include "common/volume_access.hpp"
#include "common/volume_io.hpp"
#include "common/gpu/window.hpp"
#include "common/gpu/check.hpp"
#include "head/gui/bookmarks.hpp"
#include "head/gui/camera_control.hpp"
#include "head/gui/gui_app.hpp"
#include "head/gui/gui_renderer.hpp"
#include "head/gui/gui_script.hpp"
#include "head/gui/synthetic_wall.hpp"
#include "head/wall/local_wall.hpp"

namespace voltune::gui {

namespace {

constexpr const char* kDefaultVolume = "jet:360x160x160";

// The daemons --demo started, for an exit that skips the destructors (Xlib
// calls exit() when the X server goes away): they get SIGTERM from atexit.
std::vector<pid_t> g_daemon_pids;
extern "C" void terminate_daemons() {
  for (pid_t pid : g_daemon_pids) {
    if (pid > 0) ::kill(pid, SIGTERM);
  }
}
struct DaemonPidsGuard {
  ~DaemonPidsGuard() { g_daemon_pids.clear(); }  // ~LocalWall reaps them from here on
};

Result<std::pair<std::uint32_t, std::uint32_t>> parse_size(const std::string& text) {
  unsigned w = 0, h = 0;
  char x = 0;
  if (std::sscanf(text.c_str(), "%u%c%u", &w, &x, &h) != 3 || x != 'x' || w < 320 || h < 240 || w > 16384 ||
      h > 16384) {
    return make_error("--size: expected WIDTHxHEIGHT (at least 320x240), not '" + text + "'");
  }
  return std::pair{static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h)};
}

}  // namespace

bool display_available() {
  for (const char* var : {"DISPLAY", "WAYLAND_DISPLAY"}) {
    const char* v = std::getenv(var);
    if (v != nullptr && *v != '\0') return true;
  }
  return false;
}

CLI::App* add_gui_command(CLI::App& app, GuiOptions& o) {
  CLI::App* cmd = app.add_subcommand("gui", "The head's window: wall preview and live parallel coordinates");
  cmd->add_option("--wall", o.wall, "Wall configuration (JSON); with --demo default configs/local-5x1.json");
  cmd->add_flag("--demo", o.demo, "Start the wall's display daemons on this machine (and stop them at the end)");
  cmd->add_option("--volume", o.volume, "Volume the nodes load (default jet:360x160x160): " + voltune::volume_spec_help());
  cmd->add_option("--tf", o.tf, "Transfer function (default: the volume's): " + voltune::transfer_function_help());
  cmd->add_option("--camera", o.camera, "Start view orbit:AZ,EL[,DIST]")->capture_default_str();
  cmd->add_option("--params", o.params, "Start parameters, partial JSON, e.g. '{\"sampleDist\": 1}'")->capture_default_str();
  o.param_flags.add_to(*cmd);
  cmd->add_option("--frames", o.frames, "Exit after N wall frames all nodes took part in (then --screenshot)");
  cmd->add_option("--screenshot", o.screenshot, "With --frames: PNG of the final GUI frame (+ FILE.json layout)");
  cmd->add_option("--script", o.script, "GUI script: JSON actions by wall frame (docs/gui.md)");
  cmd->add_option("--size", o.size, "Window size WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--out", o.out_dir, "Folder of exports (and of the daemon logs with --demo)")->capture_default_str();
  cmd->add_option("--bookmarks", o.bookmarks, "Views of interest file")->capture_default_str();
  cmd->add_option("--history", o.history, "Frames per node in the plot")->capture_default_str()->check(CLI::Range(1, 10000));
  cmd->add_option("--join-timeout", o.join_timeout_s, "With --frames: seconds for every node to join")
      ->capture_default_str()->check(CLI::Range(0.1, 3600.0));
  cmd->add_option("--timeout", o.timeout_s, "With --frames: give up after this many seconds")
      ->capture_default_str()->check(CLI::Range(1.0, 86400.0));
  cmd->add_option("--max-fps", o.max_fps, "GUI frame rate cap (0: none)")->capture_default_str()->check(CLI::Range(0.0, 1000.0));
  cmd->add_flag("--no-vsync", o.no_vsync, "Present without waiting for the display (mailbox / immediate)");
  cmd->add_flag("--quit-nodes", o.quit_nodes, "Tell the display daemons to exit when the window closes");
  cmd->add_flag("--insecure", o.insecure,
                "Run a wall whose sockets go beyond loopback without CURVE keys (the window says so)");
  cmd->add_option("--stats", o.stats, "Write the GUI's timing figures (JSON) here at exit");
  cmd->add_option("--device", o.device, "Vulkan device: index or name substring (or VOLTUNE_DEVICE)");
  cmd->add_flag("--validate", o.validate, "Enable the Vulkan validation layer (or VOLTUNE_VALIDATION=1)");
  cmd->add_option("--synthetic", o.synthetic, "Plot N simulated nodes (in this process, no daemons) instead of a wall")
      ->check(CLI::Range(std::size_t{1}, pcp::kMaxSyntheticNodes));
  cmd->add_option("--synthetic-seed", o.synthetic_seed, "Seed of the synthetic wall's records")->capture_default_str();
  cmd->add_option("--synthetic-slow", o.synthetic_slow, "Slow nodes the synthetic wall plants (default N/33)");
  cmd->add_option("--synthetic-rows", o.synthetic_rows,
                  "First fill the plot with R rows of an earlier synthetic session (density benchmark)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{2'000'000}));
  cmd->add_option("--plot-on", o.plot_on, "Node ids that draw the plot over their tiles on the wall")->delimiter(',');
  cmd->add_option("--plot-rect", o.plot_rect,
                  "The plot on the wall: X,Y,W,H in wall pixels (default the paper's 1760x1000 scaled to the wall, at the left)");
  cmd->add_option("--plot-opacity", o.plot_opacity, "The plot on the wall: opacity 0..1")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--density", o.density, "Plot density mode: auto, on or off")
      ->capture_default_str()->check(CLI::IsMember({"auto", "on", "off"}));
  cmd->add_option("--density-above", o.density_above, "Auto density above this many lines")
      ->capture_default_str()->check(CLI::Range(std::size_t{1}, std::size_t{10'000'000}));
  return cmd;
}

pcp::SyntheticSpec synthetic_spec(const GuiOptions& o) {
  pcp::SyntheticSpec spec;
  spec.nodes = o.synthetic;
  spec.seed = o.synthetic_seed;
  if (o.synthetic_slow) spec.slow_nodes = *o.synthetic_slow;
  return spec;
}

Result<pcp::OverlayPlacement> wall_plot_placement(const std::string& rect, double opacity, const WallConfig& wall) {
  pcp::OverlayPlacement p = pcp::default_placement(wall.wall_width, wall.wall_height);
  p.opacity = opacity;
  if (rect.empty()) return p;
  long long x = 0, y = 0, w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(rect.c_str(), "%lld,%lld,%lld,%lld%c", &x, &y, &w, &h, &tail) != 4 || w < 1 || h < 1 ||
      w > 65536 || h > 65536 || x < -(1 << 20) || y < -(1 << 20) || x > (1 << 20) || y > (1 << 20)) {
    return make_error("--plot-rect: expected X,Y,W,H in wall pixels (W and H 1..65536), not '" + rect + "'");
  }
  p.x = static_cast<std::int32_t>(x);
  p.y = static_cast<std::int32_t>(y);
  p.width = static_cast<std::uint32_t>(w);
  p.height = static_cast<std::uint32_t>(h);
  return p;
}

int run_gui_command(const GuiOptions& o) {
  if (o.synthetic > 0 && (!o.wall.empty() || o.demo)) {
    std::cerr << "voltune-head gui: --synthetic replaces --wall and --demo; give one of them\n";
    return 2;
  }
  if (o.synthetic == 0 && (o.synthetic_rows > 0 || o.synthetic_slow)) {
    std::cerr << "voltune-head gui: --synthetic-rows and --synthetic-slow need --synthetic N\n";
    return 2;
  }
  if (o.synthetic > 0 && o.synthetic_slow && *o.synthetic_slow > o.synthetic) {
    std::cerr << "voltune-head gui: --synthetic-slow " << *o.synthetic_slow << ": more slow nodes than the "
              << o.synthetic << " nodes\n";
    return 2;
  }
  const std::string wall_path = !o.wall.empty() ? o.wall : o.demo ? find_config("local-5x1.json") : std::string{};
  if (wall_path.empty() && o.synthetic == 0) {
    std::cerr << "voltune-head gui: --wall is required (or --demo for the local wall)\n";
    return 2;
  }
  if (!o.screenshot.empty() && o.frames == 0) {
    std::cerr << "voltune-head gui: --screenshot needs --frames N\n";
    return 2;
  }
  auto wall = o.synthetic > 0 ? synthetic_wall_config(synthetic_spec(o)) : load_wall_config(wall_path);
  if (!wall) {
    std::cerr << "voltune-head gui: " << wall.error().message << "\n";
    return 2;
  }
  if (auto s = check_transport_security(*wall, o.insecure, wall_path); !s) {
    std::cerr << "voltune-head gui: " << s.error().message << "\n";
    return 2;
  }
  for (const std::string& id : o.plot_on) {
    if (std::none_of(wall->nodes.begin(), wall->nodes.end(), [&](const NodeConfig& n) { return n.id == id; })) {
      std::cerr << "voltune-head gui: --plot-on: no node '" << id << "' in the wall\n";
      return 2;
    }
  }
  if (auto place = wall_plot_placement(o.plot_rect, o.plot_opacity, *wall); !place) {
    std::cerr << "voltune-head gui: " << place.error().message << "\n";
    return 2;
  }
  auto size = parse_size(o.size);
  if (!size) {
    std::cerr << "voltune-head gui: " << size.error().message << "\n";
    return 2;
  }
  auto allowed = volume_spec_for_wall(*wall, o.volume.empty() ? kDefaultVolume : o.volume);
  if (!allowed) {
    std::cerr << "voltune-head gui: --volume: " << allowed.error().message << "\n";
    return 2;
  }
  const std::string volume_spec = *allowed;
  const std::string tf_name = o.tf.empty() ? default_preset_for(volume_spec) : o.tf;
  auto tf = load_transfer_function(tf_name);
  if (!tf) {
    std::cerr << "voltune-head gui: --tf: " << tf.error().message << "\n";
    return 2;
  }
  auto orbit = parse_orbit(o.camera, "--camera");
  if (!orbit) {
    std::cerr << "voltune-head gui: " << orbit.error().message << "\n";
    return 2;
  }
  nlohmann::json params_json;
  try {
    params_json = nlohmann::json::parse(o.params);
  } catch (const nlohmann::json::exception& e) {
    std::cerr << "voltune-head gui: --params: not JSON (" << e.what() << ")\n";
    return 2;
  }
  auto json_params = apply_params(RenderParams{}, params_json, "--params");
  auto params = json_params ? o.param_flags.apply(*json_params) : json_params;
  if (!params) {
    std::cerr << "voltune-head gui: " << params.error().message << "\n";
    return 2;
  }
  std::vector<GuiAction> script;
  if (!o.script.empty()) {
    auto s = load_gui_script(o.script);
    if (!s) {
      std::cerr << "voltune-head gui: " << s.error().message << "\n";
      return 2;
    }
    script = std::move(s).value();
  }
  auto bookmarks = Bookmarks::load(o.bookmarks);
  if (!bookmarks) {
    std::cerr << "voltune-head gui: " << bookmarks.error().message << " (starting without bookmarks)\n";
    bookmarks = Bookmarks{};
  }
  // The head needs the volume's box for the camera (as `run` does).
  // It also makes the transfer-function editor's histogram.
  Box box;
  Histogram histogram;
  {
    auto volume = [&] {
      const VolumeFileScope scope(wall->data_dirs, volume_byte_limit(*wall));  // the files its header names too
      return load_volume(volume_spec);
    }();
    if (!volume) {
      std::cerr << "voltune-head gui: --volume: " << volume.error().message << "\n";
      return 2;
    }
    box = centred_box(volume->extent());
    histogram = histogram_of(*volume);
  }

  WindowOptions wo;
  wo.title = "voltune-head: " + wall->name;
  wo.width = size->first;
  wo.height = size->second;
  auto window = Window::create(wo);
  if (!window) {
    std::cerr << "voltune-head gui: " << window.error().message << " (voltune-head --demo --no-gui runs the batch demo)\n";
    return 1;
  }
  install_input_hooks((*window)->handle());  // before ImGui's GLFW backend, which chains to it
  try {
    auto renderer = GuiRenderer::create(**window, {o.validate, o.device, !o.no_vsync});
    if (!renderer) {
      std::cerr << "voltune-head gui: " << renderer.error().message << "\n";
      return 1;
    }
    std::unique_ptr<LocalWall> daemons;
    if (o.demo) {
      LocalWallOptions lw;
      lw.log_dir = o.out_dir + "/logs";
      if (o.validate || std::getenv("VOLTUNE_VALIDATION") != nullptr) lw.extra_args.push_back("--validate");
      if (o.insecure) lw.extra_args.push_back("--insecure");
      auto started = LocalWall::start(wall_path, *wall, lw);
      if (!started) {
        std::cerr << "voltune-head gui: " << started.error().message << "\n";
        return 1;
      }
      daemons = std::move(started).value();
      g_daemon_pids = daemons->pids();
      static const bool registered = std::atexit(terminate_daemons) == 0;
      (void)registered;
      // The window stays responsive however busy the daemons on this machine are.
      for (pid_t pid : daemons->pids()) {
        if (pid > 0) setpriority(PRIO_PROCESS, static_cast<id_t>(pid), 10);
      }
      std::printf("voltune-head gui: started %zu display daemons of %s (logs in %s)\n", wall->nodes.size(),
                  wall->name.c_str(), lw.log_dir.c_str());
    }
    std::unique_ptr<SyntheticWall> synthetic;
    if (o.synthetic > 0) {
      synthetic = SyntheticWall::start(*wall, synthetic_spec(o));
      std::string slow;
      for (std::size_t i : pcp::synthetic_slow_nodes(synthetic_spec(o))) slow += " " + pcp::synthetic_node_id(i);
      std::printf("voltune-head gui: synthetic wall of %zu nodes (seed %llu), slow nodes:%s\n", wall->nodes.size(),
                  static_cast<unsigned long long>(o.synthetic_seed), slow.empty() ? " none" : slow.c_str());
    }
    const DaemonPidsGuard pids_guard;  // destroyed before `daemons`
    const CameraPose home{*orbit, glm::dvec3(0.0)};
    protocol::State initial;
    initial.camera = camera_of(home, box);
    initial.params = *params;
    initial.transfer_function = *tf;
    initial.volume = volume_spec;
    initial.reference_params = reference_params(*params);
    const int rc = run_gui_app({o, *wall, box, home, *params, tf_name, std::move(histogram), std::move(script),
                                std::move(bookmarks).value(), daemons.get()},
                               **window, **renderer, initial);
    return rc;  // the renderer goes before the window, ~LocalWall reaps the daemons
  } catch (const vk::VulkanError& e) {
    std::cerr << "voltune-head gui: Vulkan error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace voltune::gui
