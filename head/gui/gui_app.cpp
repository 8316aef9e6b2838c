#include "head/gui/gui_app.hpp"

#include "head/gui/wall_plot_panel.hpp"
#include "head/pcp/overlay_geometry.hpp"

#include <signal.h>
#include <sys/resource.h>

#include <atomic>
#include <csignal>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <thread>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <nlohmann/json.hpp>

#include "common/image.hpp"
#include "common/paraview_tf.hpp"
#include "common/record_store.hpp"
#include "common/statistics.hpp"
#include "common/gpu/window.hpp"
#include "common/gpu/check.hpp"
#include "head/gui/bookmarks.hpp"
#include "head/gui/budget_panel.hpp"
#include "head/gui/camera_control.hpp"
#include "head/gui/daemon_watch.hpp"
#include "head/gui/gui_renderer.hpp"
#include "head/gui/gui_script.hpp"
#include "head/gui/panels.hpp"
#include "head/gui/pcp_view.hpp"
#include "head/gui/preview_view.hpp"
#include "head/gui/outlier_overlay.hpp"
#include "head/gui/scale_panel.hpp"
#include "head/pcp/plot_summary.hpp"
#include "head/pcp/synthetic.hpp"
#include "head/gui/tf_editor_model.hpp"
#include "head/gui/tf_editor_panel.hpp"
#include "head/gui/tf_latency.hpp"
#include "head/gui/wall_link.hpp"


namespace voltune::gui {

namespace {

using Clock = std::chrono::steady_clock;
double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Ctrl-C / SIGTERM close the window like its close button: the daemons of
// --demo are told to quit and reaped.
std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop = true; }

// Key presses as GLFW reports them. ImGui 1.86 samples key state once per
// frame, so a tap shorter than a frame would be lost; this queue keeps it.
struct KeyPress {
  int key = 0;
  int mods = 0;
};
std::vector<KeyPress> g_keys;
GLFWkeyfun g_previous_key_callback = nullptr;
extern "C" void on_key(GLFWwindow* window, int key, int scancode, int action, int mods) {
  if (action == GLFW_PRESS || action == GLFW_REPEAT) {
    if (g_keys.size() < 256) g_keys.push_back({key, mods});
  }
  if (g_previous_key_callback != nullptr) g_previous_key_callback(window, key, scancode, action, mods);
}
constexpr std::size_t kSparkline = 240;

// Timing samples of the run: all frames, and the frames with a full plot
// (every node's history full), which is what the performance target is about.
struct Samples {
  // Per GUI frame, by name; frame_interval_ms sets the frame rate.
  std::map<std::string, std::vector<double>> series;
  std::size_t frames() const {
    const auto it = series.find("frame_interval_ms");
    return it == series.end() ? 0 : it->second.size();
  }
  void add(const std::vector<std::pair<const char*, double>>& values) {
    if (frames() >= 200000) return;
    for (const auto& [name, v] : values) series[name].push_back(v);
  }
  nlohmann::json to_json() const {
    nlohmann::json j;
    j["gui_frames"] = frames();
    for (const auto& [name, v] : series) {
      if (v.empty()) continue;
      j[name] = {{"median", median(v)}, {"p99", percentile(v, 99.0)}, {"max", *std::max_element(v.begin(), v.end())}};
    }
    const double med = j.contains("frame_interval_ms") ? j["frame_interval_ms"]["median"].get<double>() : 0.0;
    j["gui_fps_median"] = med > 0.0 ? 1000.0 / med : 0.0;
    return j;
  }
};

ImageRGBA8 crop(const ImageRGBA8& image, ScreenRect r, float scale) {
  const auto clampu = [](float v, std::uint32_t hi) {
    return static_cast<std::uint32_t>(std::clamp(std::lround(v), 0l, static_cast<long>(hi)));
  };
  const std::uint32_t x0 = clampu(r.x * scale, image.width), y0 = clampu(r.y * scale, image.height);
  const std::uint32_t x1 = clampu((r.x + r.w) * scale, image.width), y1 = clampu((r.y + r.h) * scale, image.height);
  ImageRGBA8 out(std::max(1u, x1 - x0), std::max(1u, y1 - y0));
  for (std::uint32_t y = 0; y < out.height && y0 + y < image.height; ++y) {
    for (std::uint32_t x = 0; x < out.width && x0 + x < image.width; ++x) {
      std::copy_n(image.at(x0 + x, y0 + y), 4, out.at(x, y));
    }
  }
  return out;
}

nlohmann::json rect_json(ScreenRect r, float scale) {
  return {std::lround(r.x * scale), std::lround(r.y * scale), std::lround(r.w * scale), std::lround(r.h * scale)};
}

class GuiApp {
 public:
  GuiApp(const GuiOptions& o, const WallConfig& wall, Box box, CameraPose home, RenderParams params,
         TransferFunction tf, Histogram histogram, std::vector<GuiAction> script, Bookmarks bookmarks,
         LocalWall* daemons)
      : o_(o), wall_(wall), box_(box), control_(home), params_(params), editor_(std::move(tf)),
        histogram_(std::move(histogram)), script_(std::move(script)), bookmarks_(std::move(bookmarks)),
        daemons_(daemons) {
    bookmark_state_.path = o.bookmarks;
    model_.set_history_frames(o.history);
    extras_.density = o.density == "on" ? DensityMode::On : o.density == "off" ? DensityMode::Off : DensityMode::Auto;
    extras_.density_above = o.density_above;
    wall_plot_.nodes = o.plot_on;
    if (auto place = wall_plot_placement(o.plot_rect, o.plot_opacity, wall)) wall_plot_.placement = *place;  // checked before
  }

  int run(Window& window, GuiRenderer& renderer, const protocol::State& initial);

 private:
  void camera_input(const ScreenRect& preview);
  void apply_script();
  void apply_tf_script(const GuiAction& a);
  Status export_tf(const std::string& path, bool paraview);
  void send_tf();
  void send_wall_plot();  // the plot on the wall's --plot-on nodes, when it changed
  void apply_wall_plot(const GuiAction::WallPlot& w);  // a script's wall_plot action
  void side_panel(const ScreenRect& area_rect, float width);
  void plot_window(const ScreenRect& area, const ScreenRect& preview);
  void go_back(const pcp::SelectedFrame& frame);
  std::string next_export(const char* stem, const char* ext);
  Status export_csv(const std::string& path);
  void print_summary(const nlohmann::json& stats) const;
  // The window's parts this frame.
  struct FrameLayout {
    float scale = 1.0f, side = 0.0f;  // framebuffer pixels per point; the side panel's width
    ScreenRect area, preview;
  };
  std::optional<int> frame(Window& window, GuiRenderer& renderer);
  void upload_preview(GuiRenderer& renderer, const ScreenRect& preview);
  bool screenshot_due();
  int write_captures(const ImageRGBA8& frame_image, bool take_screenshot, const FrameLayout& layout);
  void update_figures(Clock::time_point frame_start);
  std::optional<int> out_of_time() const;
  nlohmann::json final_stats(const GuiRenderer& renderer) const;

  const GuiOptions& o_;
  const WallConfig& wall_;
  Box box_;
  CameraControl control_;
  RenderParams params_;
  TfEditorModel editor_;
  Histogram histogram_;
  TfEditorPanelState tf_panel_;
  std::uint64_t tf_sent_revision_ = 0;
  TfLatency tf_latency_;  // edit to wall
  std::vector<GuiAction> script_;
  std::size_t script_next_ = 0;
  Bookmarks bookmarks_;
  BookmarkPanelState bookmark_state_;
  pcp::PcpModel model_;
  std::unique_ptr<WallLink> link_;
  DaemonWatch daemons_;
  PcpView pcp_view_;
  PlotExtras extras_;               // density mode, bands
  pcp::OutlierRule outlier_rule_;
  pcp::PlotSummary summary_;        // outliers and bands, recomputed when the plot changes
  std::pair<std::uint64_t, std::uint64_t> selected_key_{~0ull, ~0ull};
  static constexpr std::size_t kSelectedListed = 2000;
  std::size_t selected_total_ = 0;
  // At scale the plot takes the wall's records in batches (PcpModel::set_holding).
  bool batch_records();
  struct Batch {
    Clock::time_point last_release{};
    double last_refresh_ms = 0.0;  // what the plot cost in the frame of the last release
    std::uint64_t releases = 0;
  } batch_;
  ViewSettings view_;
  std::map<std::uint64_t, CameraPose> frame_poses_;  // frame id -> the pose it was requested with
  std::vector<pcp::SelectedFrame> selected_;

  enum class DragMode { None, Orbit, Pan } drag_ = DragMode::None;
  ScreenRect plot_rect_, plot_window_rect_;
  bool plot_visible_ = false;
  WallPlotControl wall_plot_;          // the plot on the wall: nodes, rectangle, opacity
  BudgetPanel budget_;                 // hold budget, refine at rest, tune to budget
  std::uint64_t wall_plot_frame_ = 0;  // the plot frame last sent to the wall's nodes
  bool wall_plot_sent_ = false;        // an overlay was sent this session (hiding must follow)
  std::uint64_t wall_plot_sends_ = 0;
  nlohmann::json wall_plot_last_;      // what was sent last (--stats)
  std::optional<std::string> pending_plot_export_;
  std::optional<std::string> pending_window_export_;  // F12: the whole window
  std::optional<Clock::time_point> preview_dirty_since_;
  std::string status_;

  // Figures shown on screen.
  double fps_ = 0.0, head_ms_ = 0.0, records_ms_ = 0.0, plot_ms_ = 0.0, tiles_ms_ = 0.0, work_ms_ = 0.0;
  double render_ms_ = 0.0, wall_cpu_ms_ = 0.0;
  ImageRGBA8 preview_image_;  // the GUI thread's copy of the wall preview
  std::deque<float> head_history_;
  std::deque<Clock::time_point> frame_starts_;
  Samples all_, full_plot_;
  std::uint64_t exports_ = 0;
  bool layered_ = false;  // the plot's lines as a renderer layer

  // The loop's own state.
  struct Loop {
    Clock::time_point started{}, last_frame{};
    std::optional<Clock::time_point> finish_since;  // --frames: when the last counted frame was done
    std::optional<std::uint64_t> finish_frame;
    bool all_joined_once = false;
    std::uint64_t gui_frames = 0;
    double cpu_ms_at_start = 0.0;
    std::size_t full_lines = 0;  // lines of a full plot (nodes x history)
  } loop_;
};

std::string GuiApp::next_export(const char* stem, const char* ext) {
  char name[64];
  std::snprintf(name, sizeof(name), "%s-%03llu.%s", stem, static_cast<unsigned long long>(++exports_), ext);
  return (std::filesystem::path(o_.out_dir) / name).string();
}

Status GuiApp::export_csv(const std::string& path) {
  std::vector<MetricRecord> records;
  for (const auto& s : model_.selected_frames()) {
    if (!s.node_id.empty()) {
      if (const MetricRecord* r = link_->record(s.node_id, s.frame_id)) records.push_back(*r);
    } else {
      for (auto& r : link_->records_of_frame(s.frame_id)) records.push_back(std::move(r));
    }
  }
  if (auto st = write_csv(path, records); !st) return st;
  status_ = "wrote " + std::to_string(records.size()) + " records to " + path;
  return ok_status();
}

void GuiApp::go_back(const pcp::SelectedFrame& s) {
  const MetricRecord* r = nullptr;
  if (!s.node_id.empty()) {
    r = link_->record(s.node_id, s.frame_id);
  } else if (auto all = link_->records_of_frame(s.frame_id); !all.empty()) {
    r = link_->record(all.front().node, s.frame_id);
  }
  params_ = r != nullptr ? r->params : s.params;
  link_->set_params(params_);
  if (auto it = frame_poses_.find(s.frame_id); it != frame_poses_.end()) {
    control_.set_pose(it->second);
  } else if (r != nullptr) {
    link_->set_camera(r->camera);  // a frame of an earlier session: its exact camera
  }
  status_ = "back to frame " + std::to_string(s.frame_id) + "'s setting";
}

// From kBatchRows rows on, a refresh of the plot (lines, ranges, density,
// bands) costs tens of ms, rasterising its new layer on lavapipe hundreds:
// the records wait and go in together at most every max(250 ms, 4x the last
// refresh), so the plot spends at most a fifth of the time refreshing and the
// GUI frames between stay cheap. Brushes act at once.
bool GuiApp::batch_records() {
  constexpr std::size_t kBatchRows = 20'000;
  const bool at_scale = model_.history().size() >= kBatchRows;
  if (at_scale != model_.holding()) model_.set_holding(at_scale);
  if (!model_.holding() || model_.held() == 0) return false;
  const double wait_ms = std::max(250.0, 4.0 * batch_.last_refresh_ms);
  if (ms_between(batch_.last_release, Clock::now()) < wait_ms) return false;
  model_.release_held();
  batch_.last_release = Clock::now();
  ++batch_.releases;
  return true;
}

void GuiApp::camera_input(const ScreenRect& preview) {
  const ImGuiIO& io = ImGui::GetIO();
  const bool over_preview = !io.WantCaptureMouse && preview.contains(io.MousePos.x, io.MousePos.y);
  if (over_preview && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) drag_ = DragMode::Orbit;
  if (over_preview && (ImGui::IsMouseClicked(ImGuiMouseButton_Right) || ImGui::IsMouseClicked(ImGuiMouseButton_Middle))) {
    drag_ = DragMode::Pan;
  }
  if (drag_ == DragMode::Orbit) {
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      drag_ = DragMode::None;
    } else {
      control_.orbit_drag(io.MouseDelta.x, io.MouseDelta.y);
    }
  } else if (drag_ == DragMode::Pan) {
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Right) && !ImGui::IsMouseDown(ImGuiMouseButton_Middle)) {
      drag_ = DragMode::None;
    } else {
      control_.pan_drag(io.MouseDelta.x, io.MouseDelta.y, preview.h, box_);
    }
  }
  if (over_preview && io.MouseWheel != 0.0f) control_.zoom_steps(static_cast<double>(io.MouseWheel));
  std::vector<KeyPress> keys;
  keys.swap(g_keys);
  if (io.WantCaptureKeyboard) return;  // typing into a field
  using Key = CameraControl::Key;
  for (const KeyPress& k : keys) {
    const bool shift = (k.mods & GLFW_MOD_SHIFT) != 0;
    switch (k.key) {
      case GLFW_KEY_LEFT: control_.key(shift ? Key::PanLeft : Key::Left, box_); break;
      case GLFW_KEY_RIGHT: control_.key(shift ? Key::PanRight : Key::Right, box_); break;
      case GLFW_KEY_UP: control_.key(shift ? Key::PanUp : Key::Up, box_); break;
      case GLFW_KEY_DOWN: control_.key(shift ? Key::PanDown : Key::Down, box_); break;
      case GLFW_KEY_EQUAL: case GLFW_KEY_KP_ADD: case GLFW_KEY_PAGE_UP: control_.key(Key::ZoomIn, box_); break;
      case GLFW_KEY_MINUS: case GLFW_KEY_KP_SUBTRACT: case GLFW_KEY_PAGE_DOWN: control_.key(Key::ZoomOut, box_); break;
      case GLFW_KEY_R: case GLFW_KEY_HOME: control_.key(Key::Reset, box_); break;
      case GLFW_KEY_H: view_.show_plot = !view_.show_plot; break;
      case GLFW_KEY_B: view_.tile_borders = !view_.tile_borders; break;
      case GLFW_KEY_Z:
        if ((k.mods & GLFW_MOD_CONTROL) == 0) view_.blend_zones = !view_.blend_zones;
        else if (shift) editor_.redo();
        else editor_.undo();
        break;
      case GLFW_KEY_Y:
        if ((k.mods & GLFW_MOD_CONTROL) != 0) editor_.redo();
        break;
      case GLFW_KEY_DELETE: case GLFW_KEY_BACKSPACE:
        if (const auto sel = editor_.selected(); sel && !tf_panel_.dragging) editor_.remove_point(*sel);
        break;
      case GLFW_KEY_P: view_.pause_wall = !view_.pause_wall; break;
      case GLFW_KEY_C: link_->capture_reference(); break;
      case GLFW_KEY_G:
        model_.set_aggregation(model_.aggregation() == pcp::Aggregation::PerNode ? pcp::Aggregation::Global
                                                                                  : pcp::Aggregation::PerNode);
        break;
      case GLFW_KEY_ESCAPE: model_.clear_brushes(); break;
      case GLFW_KEY_F12: pending_window_export_ = next_export("window", "png"); break;
      default: break;
    }
  }
}

void GuiApp::apply_script() {
  while (script_next_ < script_.size() && script_[script_next_].frame <= link_->stats().full_frames) {
    const GuiAction& a = script_[script_next_++];
    if (a.camera) control_.set_pose({*a.camera, glm::dvec3(0.0)});
    if (!a.params.empty()) {
      if (auto p = apply_params(params_, a.params, "script params"); p) {
        params_ = *p;
        link_->set_params(params_);
      } else {
        status_ = p.error().message;
      }
    }
    apply_tf_script(a);
    if (a.capture_reference) link_->capture_reference();
    if (a.clear) model_.clear();
    if (a.history) model_.set_history_frames(*a.history);
    if (a.aggregation) {
      model_.set_aggregation(*a.aggregation == "global" ? pcp::Aggregation::Global : pcp::Aggregation::PerNode);
    }
    if (a.density) {
      extras_.density = *a.density == "on" ? DensityMode::On : *a.density == "off" ? DensityMode::Off : DensityMode::Auto;
    }
    if (a.node_bands) extras_.bands = *a.node_bands;
    if (a.refinement_passes) model_.set_show_refinement(*a.refinement_passes);
    if (a.wall_plot) apply_wall_plot(*a.wall_plot);
    if (a.tune_budget) budget_.start_tune(*link_, *a.tune_budget);
    if (a.refine_at_rest) budget_.set_refine_at_rest(*link_, *a.refine_at_rest);
    if (a.hold_budget) {
      budget_.hold(*link_, **a.hold_budget > 0.0 ? std::optional<double>(**a.hold_budget) : std::nullopt, status_);
    }
    if (a.colour) {
      model_.set_colour_mode(*a.colour == "chronological" ? pcp::ColourMode::Chronological : pcp::ColourMode::ByNode);
    }
    if (a.clear_brushes) model_.clear_brushes();
    if (a.brush) {
      const auto id = *pcp::axis_by_key(a.brush->axis);
      model_.set_visible(id, true);
      model_.add_brush_normalised(id, a.brush->t0, a.brush->t1);
    }
    if (a.bookmark) {
      bookmarks_.save(*a.bookmark, control_.pose());
      if (!bookmark_state_.path.empty()) (void)bookmarks_.write(bookmark_state_.path);
    }
    if (a.recall) {
      if (auto pose = bookmarks_.recall(*a.recall)) control_.set_pose(*pose);
    }
    if (a.export_csv) {
      if (auto st = export_csv(*a.export_csv); !st) status_ = st.error().message;
    }
    if (a.export_plot) pending_plot_export_ = *a.export_plot;
    std::fprintf(stderr, "[voltune-head gui] script: action for frame %llu done\n",
                 static_cast<unsigned long long>(a.frame));
  }
}

void GuiApp::apply_tf_script(const GuiAction& a) {
  if (a.tf) {
    if (auto tf = load_transfer_function(*a.tf); tf) editor_.load(std::move(tf).value());
    else status_ = tf.error().message;
  }
  if (a.tf_points) {
    if (auto r = editor_.set_points(*a.tf_points); !r) status_ = r.error().message;
  }
  if (a.tf_point) {
    const TfPointEdit& e = *a.tf_point;
    bool done = false;
    switch (e.kind) {
      case TfPointEdit::Kind::Add:
        done = editor_.add_point(TfPoint{e.value, {e.rgb.r, e.rgb.g, e.rgb.b, e.alpha}}).has_value();
        break;
      case TfPointEdit::Kind::Move: done = editor_.move_point(e.index, e.value, e.alpha); break;
      case TfPointEdit::Kind::Delete: done = editor_.remove_point(e.index); break;
      case TfPointEdit::Kind::Colour: done = editor_.set_colour(e.index, e.rgb); break;
    }
    if (!done) status_ = "script tf_point: nothing changed (index out of range, too close to a point, or the last point)";
  }
  for (unsigned i = 0; i < a.tf_undo; ++i) editor_.undo();
  for (unsigned i = 0; i < a.tf_redo; ++i) editor_.redo();
  for (auto [path, paraview] : {std::pair{&a.export_tf, false}, std::pair{&a.export_tf_paraview, true}}) {
    if (!*path) continue;
    if (auto st = export_tf(**path, paraview); !st) status_ = st.error().message;
  }
}

Status GuiApp::export_tf(const std::string& path, bool paraview) {
  nlohmann::json j;
  if (paraview) {
    auto pv = to_paraview_json(editor_.tf());
    if (!pv) return pv.error();
    j = std::move(pv).value();
  } else {
    j = editor_.tf().to_json();
  }
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) return make_error(path + ": cannot write the transfer function");
  status_ = "wrote the transfer function '" + editor_.tf().name + "' to " + path;
  tf_panel_.status = status_;
  return ok_status();
}

// Once per GUI frame at most: a drag's many moves go out as one state (and
// the wall link folds what comes before the lock is free into one broadcast).
void GuiApp::send_tf() {
  if (editor_.revision() == tf_sent_revision_) return;
  tf_sent_revision_ = editor_.revision();
  if (!link_->wanted().transfer_function.points.empty() &&
      link_->wanted().transfer_function.to_json() == editor_.tf().to_json()) {
    return;  // e.g. an undo back to what was sent
  }
  link_->set_transfer_function(editor_.tf());
  tf_latency_.sent(editor_.tf().name, Clock::now(), link_->stats().last_frame_id);
}

void GuiApp::side_panel(const ScreenRect& r, float width) {
  ImGui::SetNextWindowPos(ImVec2(r.w, 0.0f));
  ImGui::SetNextWindowSize(ImVec2(width, r.h));
  // No background of its own: the cleared frame has the window colour.
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                 ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBringToFrontOnFocus |
                                 ImGuiWindowFlags_NoBackground;
  const std::string title = "voltune-head: " + wall_.name + "###side";
  ImGui::Begin(title.c_str(), nullptr, flags);
  const WallStats& st = link_->stats();
  ImGui::Text("GUI %.0f fps   head %.2f ms/frame", fps_, head_ms_);
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("head, on the GUI thread: collecting the records (hand-over from the wall thread, into the\n"
                      "plot and the store) %.2f ms + plot (layout, draw list) %.2f ms.\n"
                      "The wall thread receives and parses the messages (CPU %.2f ms since the last frame), of which\n"
                      "preview tiles %.2f ms, beside it. Whole GUI frame (without sleep) %.2f ms, of which Vulkan\n"
                      "render and present %.2f ms",
                      records_ms_, plot_ms_, wall_cpu_ms_, tiles_ms_, work_ms_, render_ms_);
  }
  ImGui::Text("  records %.2f + plot %.2f ms", records_ms_, plot_ms_);
  ImGui::TextDisabled("  wall thread: CPU %.2f ms, of which tiles %.2f", wall_cpu_ms_, tiles_ms_);
  if (!head_history_.empty()) {
    std::vector<float> h(head_history_.begin(), head_history_.end());
    ImGui::PlotLines("##head_ms", h.data(), static_cast<int>(h.size()), 0, "head ms per frame", 0.0f, 2.0f,
                     ImVec2(ImGui::GetContentRegionAvail().x, 36.0f));
  }
  ImGui::Text("wall: frame %llu, %.0f ms, %.1f fps", static_cast<unsigned long long>(st.last_frame_id), st.wall_ms,
              st.wall_fps);
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("slowest node's frame time of the last frame; frame lock %.1f ms, of which %.1f ms overhead",
                      st.lock_ms, st.lock_overhead_ms);
  }
  ImGui::Text("input: %llu events -> %llu states", static_cast<unsigned long long>(st.input_events),
              static_cast<unsigned long long>(st.state_broadcasts));
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("camera and parameter changes are coalesced: one state per wall frame at most\n"
                      "(the last broadcast folded %u changes)", st.last_coalesced);
  }
  const auto& pose = control_.pose();
  ImGui::Text("camera: orbit:%.0f,%.0f,%.2f%s", pose.orbit.azimuth, pose.orbit.elevation, pose.orbit.distance,
              pose.pan == glm::dvec3(0.0) ? "" : " (panned)");
  if (!status_.empty()) ImGui::TextWrapped("%s", status_.c_str());
  ImGui::Checkbox("pause the wall", &view_.pause_wall);

  if (ImGui::CollapsingHeader("Parameters", ImGuiTreeNodeFlags_DefaultOpen)) {
    const ParameterRequest req = parameter_panel(params_, *link_);
    if (req.params_changed) link_->set_params(params_);
    if (req.capture_reference) link_->capture_reference();
    if (req.clear_measurements) link_->clear_measurements();
    budget_.draw(*link_, status_);
  }
  if (ImGui::CollapsingHeader("Transfer function", ImGuiTreeNodeFlags_DefaultOpen)) {
    const TfEditorRequest req = tf_editor_panel(editor_, histogram_, tf_panel_);
    for (auto [asked, paraview] : {std::pair{req.export_voltune, false}, std::pair{req.export_paraview, true}}) {
      if (!asked) continue;
      const std::string path = next_export(paraview ? "tf-paraview" : "tf", "json");
      if (auto written = export_tf(path, paraview); !written) tf_panel_.status = status_ = written.error().message;
    }
  }
  if (ImGui::CollapsingHeader("Views of interest")) {
    if (auto pose_to = bookmark_panel(bookmarks_, bookmark_state_, control_.pose())) control_.set_pose(*pose_to);
  }
  if (ImGui::CollapsingHeader("Plot at scale: density, outliers", ImGuiTreeNodeFlags_DefaultOpen)) {
    scale_panel(model_, extras_, outlier_rule_, summary_, pcp_view_);
  }
  if (ImGui::CollapsingHeader("Nodes", ImGuiTreeNodeFlags_DefaultOpen)) node_panel(*link_);
  if (ImGui::CollapsingHeader("Plot on the wall", wall_plot_.nodes.empty() ? 0 : ImGuiTreeNodeFlags_DefaultOpen)) {
    wall_plot_panel(wall_plot_, wall_);
  }
  if (ImGui::CollapsingHeader("Plot")) {
    const PlotRequest req = plot_panel(model_, view_);
    if (req.clear_history) model_.clear();
    if (req.export_png) pending_plot_export_ = next_export("plot", "png");
    if (req.export_csv) {
      if (auto s = export_csv(next_export("selected", "csv")); !s) status_ = s.error().message;
    }
  }
  if (ImGui::CollapsingHeader("Selected frames", ImGuiTreeNodeFlags_DefaultOpen)) {
    // Again only when the plot or the brushes changed: at 1e5 rows this list is tens of ms.
    if (const std::pair key{model_.revision(), model_.brush_revision()}; key != selected_key_) {
      selected_ = model_.selected_frames(kSelectedListed);
      selected_total_ = selected_.size() < kSelectedListed ? selected_.size() : model_.selected_count();
      selected_key_ = key;
    }
    ImGui::BeginChild("selected_child", ImVec2(0.0f, std::max(120.0f, ImGui::GetContentRegionAvail().y - 4.0f)));
    if (selected_total_ > selected_.size()) {
      ImGui::TextDisabled("%zu selected, the newest %zu listed (export selected CSV writes all)", selected_total_,
                          selected_.size());
    }
    if (auto go = selection_panel(selected_, model_.has_active_brushes())) go_back(*go);
    ImGui::EndChild();
  }
  if (ImGui::CollapsingHeader("Keys and mouse")) {
    ImGui::TextWrapped(
        "Preview: left drag orbit, right/middle drag pan, wheel zoom. Arrows orbit, Shift+arrows pan, +/- or "
        "PgUp/PgDn zoom, R/Home reset view. H plot on/off, B tile borders, Z blend zones, P pause wall, "
        "Transfer function: click adds a point, drag moves it, right click deletes it; Delete/Backspace deletes "
        "the selected point, Ctrl+Z undo, Ctrl+Y or Ctrl+Shift+Z redo. "
        "C capture reference, G per node / whole wall, Esc clear brushes, F12 screenshot. Plot: drag along an axis to brush, click "
        "an axis to clear its brushes, drag a label to move the axis, right-click an axis for its menu.");
  }
  ImGui::End();
}

void GuiApp::plot_window(const ScreenRect& area, const ScreenRect& preview) {
  plot_visible_ = false;
  if (!view_.show_plot) return;
  const float top = preview.y + preview.h * 0.72f;
  ImGui::SetNextWindowPos(ImVec2(area.x + 8.0f, top), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(area.w - 16.0f, std::max(200.0f, area.h - top - 8.0f)), ImGuiCond_FirstUseEver);
  char title[160];
  std::snprintf(title, sizeof(title), "Parallel coordinates: %zu %s, %zu axes, %.2f ms###pcp",
                pcp_view_.lines_drawn(), pcp_view_.density_shown() ? "rows (density)" : "lines",
                model_.visible_axes().size(), pcp_view_.last_ms());
  // The background is the renderer's: the preview under the plot is shown
  // dimmed by plot_alpha, elsewhere the cleared frame is the window colour.
  if (ImGui::Begin(title, &view_.show_plot,
                   ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBackground)) {
    PcpView::legend(model_);
    const auto t0 = Clock::now();
    summary_.update(model_, outlier_rule_);
    extras_.summary = &summary_;
    plot_ms_ = ms_between(t0, Clock::now()) + pcp_view_.draw(model_, {}, layered_, extras_);
    plot_rect_ = pcp_view_.canvas();
    const ImVec2 p = ImGui::GetWindowPos(), s = ImGui::GetWindowSize();
    plot_window_rect_ = {p.x, p.y, s.x, s.y};
    plot_visible_ = true;
  }
  ImGui::End();
}

void GuiApp::print_summary(const nlohmann::json& stats) const {
  const auto fig = [&](const char* group, const char* key, const char* what) {
    const auto& g = stats[group];
    if (!g.contains(key) || g[key].is_null()) return;
    std::printf("  %-34s median %7.3f   p99 %7.3f   max %7.3f\n", what, g[key]["median"].get<double>(),
                g[key]["p99"].get<double>(), g[key]["max"].get<double>());
  };
  for (const char* group : {"all_frames", "full_plot_frames"}) {
    if (stats[group]["gui_frames"].get<std::size_t>() == 0) continue;
    std::printf("voltune-head gui: %s: %zu GUI frames, %.1f fps (median)\n", group,
                stats[group]["gui_frames"].get<std::size_t>(), stats[group]["gui_fps_median"].get<double>());
    fig(group, "head_ms", "head ms (records + plot)");
    fig(group, "records_ms", "  records ms (hand-over, into plot)");
    fig(group, "plot_ms", "  plot ms (layout, draw list)");
    fig(group, "frame_work_ms", "GUI frame work ms (without sleep)");
    fig(group, "render_ms", "  of which render + present ms");
    fig(group, "wall_thread_cpu_ms", "wall thread: CPU ms (beside the GUI)");
    fig(group, "wall_thread_tiles_ms", "  of which tiles decode ms");
  }
}

namespace {
double process_cpu_ms() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) * 1000.0 +
         static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1000.0;
}
}  // namespace

void GuiApp::upload_preview(GuiRenderer& renderer, const ScreenRect& preview) {
  // A new picture goes to the GPU once a wall frame's tiles are all in (or
  // 1 s after the first of them), not once per tile.
  bool upload = false;
  if (link_->preview().changed) {
    if (!preview_dirty_since_) preview_dirty_since_ = Clock::now();
    std::uint64_t newest = 0, oldest_live = ~std::uint64_t{0};
    for (std::size_t i = 0; i < wall_.nodes.size(); ++i) {
      newest = std::max(newest, link_->preview().node_frames[i]);
      if (link_->nodes()[i].live) oldest_live = std::min(oldest_live, link_->preview().node_frames[i]);
    }
    const bool frame_complete = oldest_live >= newest && link_->plot_frame() >= newest;
    if (frame_complete || ms_between(*preview_dirty_since_, Clock::now()) > 1000.0) {
      upload = link_->take_preview(preview_image_);
      preview_dirty_since_.reset();
    }
  } else if (preview_image_.width == 0) {
    upload = link_->take_preview(preview_image_);
  }
  renderer.set_preview(preview_image_, upload, preview, plot_visible_ ? plot_window_rect_ : ScreenRect{},
                       view_.plot_alpha);
  renderer.set_layer(plot_visible_ && layered_ ? pcp_view_.line_layer() : nullptr, pcp_view_.line_layer_key(),
                     plot_rect_);
}

bool GuiApp::screenshot_due() {
  // --frames: after the last full wall frame, wait for its tiles, then take the screenshot.
  if (o_.frames > 0 && !loop_.finish_frame && link_->stats().full_frames >= o_.frames) {
    loop_.finish_frame = link_->stats().last_frame_id;
    loop_.finish_since = Clock::now();
  }
  if (!loop_.finish_frame) return false;
  bool tiles_in = true;
  for (std::size_t i = 0; i < wall_.nodes.size(); ++i) {
    tiles_in = tiles_in && link_->preview().node_frames[i] >= *loop_.finish_frame && !link_->preview().changed;
  }
  const double since = ms_between(*loop_.finish_since, Clock::now());
  return (tiles_in && since > 150.0) || since > 3000.0;
}

int GuiApp::write_captures(const ImageRGBA8& frame_image, bool take_screenshot, const FrameLayout& layout) {
  int rc = 0;
  if (pending_plot_export_) {
    if (!plot_visible_) {
      status_ = "plot export: the plot is hidden";
    } else if (auto s = write_png(*pending_plot_export_, crop(frame_image, plot_window_rect_, layout.scale)); !s) {
      status_ = s.error().message;
    } else {
      status_ = "wrote the plot to " + *pending_plot_export_;
    }
    pending_plot_export_.reset();
  }
  if (pending_window_export_) {
    auto s = write_png(*pending_window_export_, frame_image);
    status_ = s ? "wrote the window to " + *pending_window_export_ : s.error().message;
    pending_window_export_.reset();
  }
  if (!take_screenshot || o_.screenshot.empty()) return rc;
  if (auto s = write_png(o_.screenshot, frame_image); !s) {
    std::cerr << "voltune-head gui: " << s.error().message << "\n";
    rc = 1;
  } else {
    std::printf("voltune-head gui: wrote %s (%ux%u)\n", o_.screenshot.c_str(), frame_image.width, frame_image.height);
  }
  // Where everything was, for tests/gui/check_screenshot.py.
  nlohmann::json j;
  j["window"] = {frame_image.width, frame_image.height};
  j["preview"] = rect_json(layout.preview, layout.scale);
  j["plot"] = plot_visible_ ? rect_json(plot_rect_, layout.scale) : nlohmann::json(nullptr);
  j["plot_window"] = plot_visible_ ? rect_json(plot_window_rect_, layout.scale) : nlohmann::json(nullptr);
  j["side_panel"] = rect_json({layout.area.w, 0.0f, layout.side, layout.area.h}, layout.scale);
  for (std::size_t i = 0; i < wall_.nodes.size(); ++i) {
    const auto c = pcp::node_colour(i);
    j["node_colours"].push_back({std::lround(c.r * 255.0f), std::lround(c.g * 255.0f), std::lround(c.b * 255.0f)});
  }
  j["lines"] = model_.lines().size();
  j["visible_axes"] = model_.visible_axes().size();
  j["density"] = pcp_view_.density_shown();
  for (const auto& o : summary_.outliers().outliers) j["outliers"].push_back(model_.node_ids()[o.node]);
  if (!j.contains("outliers")) j["outliers"] = nlohmann::json::array();
  j["outlier_colour"] = {std::lround(kOutlierColour.r * 255.0f), std::lround(kOutlierColour.g * 255.0f),
                         std::lround(kOutlierColour.b * 255.0f)};
  if (o_.synthetic > 0) {
    j["synthetic_slow_nodes"] = nlohmann::json::array();
    for (std::size_t i : pcp::synthetic_slow_nodes(synthetic_spec(o_))) j["synthetic_slow_nodes"].push_back(pcp::synthetic_node_id(i));
  }
  std::ofstream(o_.screenshot + ".json") << j.dump(2) << "\n";
  return rc;
}

void GuiApp::update_figures(Clock::time_point frame_start) {
  const auto now = Clock::now();
  work_ms_ = ms_between(frame_start, now);
  const double interval = ms_between(loop_.last_frame, frame_start);
  loop_.last_frame = frame_start;
  head_ms_ = records_ms_ + plot_ms_;
  // Frames per second over the last second.
  frame_starts_.push_back(frame_start);
  while (frame_starts_.size() > 2 && frame_start - frame_starts_.front() > std::chrono::seconds(1)) {
    frame_starts_.pop_front();
  }
  if (frame_starts_.size() >= 2) {
    fps_ = static_cast<double>(frame_starts_.size() - 1) /
           std::max(1e-9, ms_between(frame_starts_.front(), frame_starts_.back()) / 1000.0);
  }
  head_history_.push_back(static_cast<float>(head_ms_));
  while (head_history_.size() > kSparkline) head_history_.pop_front();
  bool all_live = true;
  for (const auto& n : link_->nodes()) all_live = all_live && n.live;
  loop_.all_joined_once = loop_.all_joined_once || all_live;
  if (loop_.gui_frames > 1 && interval > 0.0) {  // the first frame has no interval
    const std::vector<std::pair<const char*, double>> sample = {
        {"frame_interval_ms", interval}, {"frame_work_ms", work_ms_},   {"render_ms", render_ms_},
        {"head_ms", head_ms_},           {"records_ms", records_ms_},   {"plot_ms", plot_ms_},
        {"wall_thread_cpu_ms", wall_cpu_ms_}, {"wall_thread_tiles_ms", tiles_ms_}};
    all_.add(sample);
    if (model_.aggregation() == pcp::Aggregation::PerNode && model_.lines().size() >= loop_.full_lines &&
        model_.visible_axes().size() >= 12) {
      full_plot_.add(sample);
    }
  }
}

std::optional<int> GuiApp::out_of_time() const {
  if (o_.frames == 0) return std::nullopt;
  if (!daemons_.exited().empty()) {  // a scripted run cannot be what it was asked to be
    std::cerr << "voltune-head gui: " << daemons_.exited().size()
              << " display daemon(s) ended during the scripted run (see above); exit 1\n";
    return 1;
  }
  const double elapsed_s = ms_between(loop_.started, Clock::now()) / 1000.0;
  if (!loop_.all_joined_once && elapsed_s > o_.join_timeout_s) {
    std::cerr << "voltune-head gui: not every node joined within " << o_.join_timeout_s << " s\n";
    return 1;
  }
  if (elapsed_s > o_.timeout_s) {
    std::cerr << "voltune-head gui: " << link_->stats().full_frames << " of " << o_.frames
              << " wall frames within the timeout of " << o_.timeout_s << " s\n";
    return 1;
  }
  return std::nullopt;
}

nlohmann::json GuiApp::final_stats(const GuiRenderer& renderer) const {
  nlohmann::json stats;
  // CPU time of this process (its llvmpipe threads included) per GUI frame:
  // a cost figure that other load on the machine disturbs less than wall time.
  stats["cpu_ms_per_gui_frame"] =
      loop_.gui_frames > 0 ? (process_cpu_ms() - loop_.cpu_ms_at_start) / static_cast<double>(loop_.gui_frames) : 0.0;
  stats["all_frames"] = all_.to_json();
  stats["full_plot_frames"] = full_plot_.to_json();
  stats["full_plot"] = {{"nodes", wall_.nodes.size()}, {"frames_per_node", model_.history_frames()},
                        {"lines", loop_.full_lines}, {"axes_at_least", 12}};
  stats["wall"] = {{"frames_done", link_->stats().frames_done}, {"full_frames", link_->stats().full_frames},
                   {"state_broadcasts", link_->stats().state_broadcasts},
                   {"input_events", link_->stats().input_events}, {"wall_ms_last", link_->stats().wall_ms}};
  stats["tf_edits"] = tf_latency_.stats(editor_.tf().name);
  stats["reference_landings"] = link_->reference_landing().stats();
  stats["device"] = renderer.device_name();
  stats["window"] = {renderer.extent().width, renderer.extent().height};
  stats["validation_messages"] = renderer.validation_messages();
  stats["imgui_triangles_last_frame"] = ImGui::GetIO().MetricsRenderIndices / 3;
  stats["wall_plot"] = {{"sent", wall_plot_sends_}, {"last", wall_plot_last_}};
  budget_.add_stats(*link_, stats);
  stats["plot_scale"] = {{"rows", model_.lines().size()}, {"density", pcp_view_.density_shown()},
                         {"batched_releases", batch_.releases}, {"last_refresh_ms", batch_.last_refresh_ms},
                         {"density_bin_ms_last", pcp_view_.density().last_bin_ms()},
                         {"density_select_ms_last", pcp_view_.density().last_select_ms()},
                         {"summary_ms_last", summary_.last_ms()},
                         {"refinement_rows", model_.history().refinement_size()},
                         {"refinement_shown", model_.show_refinement()}};
  for (const auto& o : summary_.outliers().outliers) {
    stats["plot_scale"]["outliers"].push_back({{"node", model_.node_ids()[o.node]}, {"median", o.median},
                                               {"ratio", o.ratio}, {"score", o.score}});
  }
  stats["plot_labels"] = {{"shown", pcp_view_.labels_shown()}, {"dropped", pcp_view_.labels_dropped()}};
  stats["plot_layer"] = {{"used", layered_}, {"rebuilds", pcp_view_.layer_rebuilds()},
                         {"renders", renderer.layer_renders()}, {"gui_frames", loop_.gui_frames}};
  return stats;
}

// One GUI frame: input, the wall link, the panels, the picture, captures.
// Returns an exit code once the loop should end.
std::optional<int> GuiApp::frame(Window& window, GuiRenderer& renderer) {
  const auto frame_start = Clock::now();
  ++loop_.gui_frames;
  window.poll_events();
  renderer.begin_frame(o_.frames > 0);  // --frames: a script drives, not the pointer
  const ImGuiIO& io = ImGui::GetIO();
  FrameLayout layout;
  layout.scale = io.DisplayFramebufferScale.x > 0.0f ? io.DisplayFramebufferScale.x : 1.0f;
  layout.side = std::clamp(io.DisplaySize.x * 0.3f, 300.0f, 440.0f);
  layout.area = {0.0f, 0.0f, std::max(1.0f, io.DisplaySize.x - layout.side), io.DisplaySize.y};
  layout.preview = fit_preview(wall_, layout.area);
  const auto preview_width = static_cast<std::uint32_t>(std::max(1l, std::lround(layout.preview.w * layout.scale)));

  camera_input(layout.preview);
  if (control_.changed()) link_->set_camera(camera_of(control_.pose(), box_), control_.take_changes());
  // After the last counted frame (--frames) the wall stops, so the screenshot shows those frames.
  link_->set_paused(view_.pause_wall || loop_.finish_frame.has_value());
  for (const std::uint64_t requested : link_->update(preview_width)) frame_poses_[requested] = control_.pose();
  if (auto tuned = budget_.take_tune_choice(*link_, status_)) {  // the tuner's choice: the user's setting now
    params_ = *tuned;
    link_->set_params(params_);
  }
  while (frame_poses_.size() > 4096) frame_poses_.erase(frame_poses_.begin());
  records_ms_ = link_->timings().update_ms;
  const bool released = batch_records();
  tiles_ms_ = link_->timings().wall_thread_tiles_ms;
  wall_cpu_ms_ = link_->timings().wall_thread_cpu_ms;
  apply_script();

  plot_ms_ = 0.0;
  plot_window(layout.area, layout.preview);
  const double refresh_plot_ms = plot_ms_;
  draw_preview_overlays(ImGui::GetBackgroundDrawList(), layout.preview, *link_, view_,
                        plot_visible_ ? plot_window_rect_ : ScreenRect{});
  daemons_.poll();
  daemons_.draw(layout.preview);
  if (extras_.bands) {
    draw_outlier_tiles(ImGui::GetBackgroundDrawList(), layout.preview, wall_, model_, summary_.outliers(),
                       plot_visible_ ? plot_window_rect_ : ScreenRect{});
  }
  side_panel(layout.area, layout.side);
  send_tf();
  send_wall_plot();
  if (const std::uint64_t f = link_->plot_frame(); tf_latency_.wants(f)) {
    tf_latency_.frame_records(f, link_->records_of_frame(f), wall_.nodes.size(), Clock::now());
  }
  ImGui::Render();
  upload_preview(renderer, layout.preview);

  const bool take_screenshot = screenshot_due();
  const bool capture = take_screenshot || pending_plot_export_.has_value() || pending_window_export_.has_value();
  ImageRGBA8 frame_image;
  const auto render_start = Clock::now();
  const bool rendered = renderer.render(capture ? &frame_image : nullptr);
  render_ms_ = ms_between(render_start, Clock::now());
  // A refresh costs its plot work and rasterising the new layer (lavapipe: most of it).
  if (released) batch_.last_refresh_ms = refresh_plot_ms + render_ms_;
  int rc = 0;
  if (capture && rendered && frame_image.width > 0) {
    rc = write_captures(frame_image, take_screenshot, layout);
  } else if (capture && rendered && take_screenshot) {
    std::cerr << "voltune-head gui: this window surface cannot be read back (no screenshot)\n";
    rc = 1;
  }
  update_figures(frame_start);
  if (take_screenshot && rendered) return rc;
  if (auto timed_out = out_of_time()) return timed_out;
  if (o_.max_fps > 0.0) {
    const double left = 1000.0 / o_.max_fps - ms_between(frame_start, Clock::now());
    if (left > 0.5) std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(left * 1000.0)));
  }
  return std::nullopt;
}

void GuiApp::apply_wall_plot(const GuiAction::WallPlot& w) {
  if (w.on) {
    std::vector<std::string> known;
    for (const std::string& id : *w.on) {
      if (std::any_of(wall_.nodes.begin(), wall_.nodes.end(), [&](const NodeConfig& n) { return n.id == id; })) {
        known.push_back(id);
      } else {
        status_ = "wall_plot: no node '" + id + "' in the wall";
      }
    }
    wall_plot_.nodes = std::move(known);
  }
  if (w.rect) {
    wall_plot_.placement.x = static_cast<std::int32_t>(std::clamp<std::int64_t>((*w.rect)[0], -(1 << 20), 1 << 20));
    wall_plot_.placement.y = static_cast<std::int32_t>(std::clamp<std::int64_t>((*w.rect)[1], -(1 << 20), 1 << 20));
    wall_plot_.placement.width = static_cast<std::uint32_t>((*w.rect)[2]);
    wall_plot_.placement.height = static_cast<std::uint32_t>((*w.rect)[3]);
  }
  if (w.opacity) wall_plot_.placement.opacity = *w.opacity;
  if (w.shown) wall_plot_.shown = *w.shown;
  wall_plot_.changed = true;
}

void GuiApp::send_wall_plot() {
  if (wall_plot_.nodes.empty() && !wall_plot_sent_) return;
  // Shown unless hidden in the panel or with the head's plot window (H);
  // new records each wall frame; any change in the panel at once.
  const bool shown = wall_plot_.shown && view_.show_plot && !wall_plot_.nodes.empty();
  const std::uint64_t frame = link_->plot_frame();
  if (!wall_plot_.changed && (frame == wall_plot_frame_ || !shown)) return;
  pcp::OverlayPlacement place = wall_plot_.placement;
  place.visible = shown;
  link_->set_overlay(wall_plot_.nodes, pcp::make_plot_overlay(model_, place));
  wall_plot_frame_ = frame;
  wall_plot_sent_ = true;
  wall_plot_.changed = false;
  ++wall_plot_sends_;
  wall_plot_last_ = {{"visible", shown}, {"nodes", wall_plot_.nodes},
                     {"rect", {place.x, place.y, place.width, place.height}}, {"opacity", place.opacity}};
}

int GuiApp::run(Window& window, GuiRenderer& renderer, const protocol::State& initial) {
  const auto [fb0w, fb0h] = window.framebuffer_size();
  auto link = WallLink::open(wall_, initial, model_, std::max(1u, fb0w * 2 / 3), o_.insecure);
  if (!link) {
    std::cerr << "voltune-head gui: " << link.error().message << "\n";
    return 1;
  }
  link_ = std::move(link).value();
  if (o_.synthetic_rows > 0) {
    // An earlier session's rows first (frame ids 1..R/N; live frames of the same id replace them).
    const pcp::SyntheticSpec spec = synthetic_spec(o_);
    const std::size_t per_node = (o_.synthetic_rows + spec.nodes - 1) / spec.nodes;
    model_.set_history_frames(std::max(model_.history_frames(), per_node));
    pcp::SyntheticScene scene{initial.volume, initial.transfer_function.name, initial.camera, initial.params};
    pcp::for_each_session_record(spec, o_.synthetic_rows, scene, [&](const MetricRecord& r) { model_.add(r); });
    std::printf("voltune-head gui: the plot holds %zu rows of a synthetic session\n", model_.lines().size());
  }
  layered_ = renderer.layers_supported();
  loop_.started = loop_.last_frame = Clock::now();
  loop_.cpu_ms_at_start = process_cpu_ms();
  loop_.full_lines = wall_.nodes.size() * std::max<std::size_t>(1, model_.history_frames());
  int rc = 0;
  while (!window.should_close() && !g_stop) {
    if (auto done = frame(window, renderer)) {
      rc = *done;
      break;
    }
  }
  if (o_.demo || o_.quit_nodes) link_->quit_nodes();
  const nlohmann::json stats = final_stats(renderer);
  if (o_.frames > 0) print_summary(stats);
  if (!o_.stats.empty()) std::ofstream(o_.stats) << stats.dump(2) << "\n";
  if (renderer.validation_messages() > 0) {
    std::cerr << "voltune-head gui: the validation layer reported " << renderer.validation_messages()
              << " message(s); last: " << renderer.last_validation_message() << "\n";
    rc = 1;
  }
  return rc;
}

}  // namespace

void install_input_hooks(GLFWwindow* window) {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  g_previous_key_callback = glfwSetKeyCallback(window, on_key);
}

int run_gui_app(GuiAppSetup s, Window& window, GuiRenderer& renderer, const protocol::State& initial) {
  GuiApp app(s.options, s.wall, s.box, s.home, s.params, initial.transfer_function, std::move(s.histogram),
             std::move(s.script), std::move(s.bookmarks), s.daemons);
  return app.run(window, renderer, initial);
}

}  // namespace voltune::gui
