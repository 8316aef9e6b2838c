#include "head/wall/run_command.hpp"

#include <algorithm>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "common/atomic_file.hpp"
#include "common/image.hpp"
#include "common/record_store.hpp"
#include "common/statistics.hpp"
#include "common/volume_access.hpp"
#include "common/volume_io.hpp"
#include "head/pcp/overlay_geometry.hpp"
#include "head/wall/local_wall.hpp"
#include "head/wall/image.hpp"
#include "head/wall/run_control.hpp"
#include "head/wall/session.hpp"

namespace voltune {

CLI::App* add_run_command(CLI::App& app, RunCommandOptions& o) {
  CLI::App* cmd = app.add_subcommand("run", "Run a batch session on the wall (camera path, parameters, frames)");
  cmd->add_option("--wall", o.wall, "Wall configuration (JSON)")->required();
  cmd->add_option("--script", o.script, "Session script (JSON, see docs/wall.md)")->required();
  cmd->add_option("--out", o.run.out_dir, "Output folder")->capture_default_str();
  cmd->add_flag("--overwrite", o.run.overwrite, "Replace the files of an earlier run in the output folder");
  cmd->add_option("--join-timeout", o.join_timeout_s, "Seconds to wait for every node to join")
      ->capture_default_str()->check(CLI::Range(0.1, 3600.0));
  cmd->add_flag("--local", o.run.local, "Start the wall's display daemons on this machine for the run");
  cmd->add_flag("--quit-nodes", o.run.quit_nodes, "Tell the display daemons to exit at the end");
  cmd->add_option("--budget-ms", o.budget_ms,
                  "Frame budget for the slowest node's time (ms): the live controller holds it (replaces the script's budget_ms)");
  cmd->add_option("--controller", o.run.controller, "Budget controller: voltune, vtk or dfr (replaces the script's)");
  cmd->add_flag("--insecure", o.run.insecure,
                "Run a wall whose sockets go beyond loopback without CURVE keys (docs/wall.md, security)");
  cmd->add_option("--frame-scale", o.frame_scale,
                  "A shorter run of the same script: every step's frames times F (at least 1 each)")
      ->capture_default_str()->check(CLI::Range(0.001, 1.0));
  return cmd;
}

int run_run_command(const RunCommandOptions& o) {
  auto wall = load_wall_config(o.wall);
  if (!wall) {
    std::cerr << "voltune-head run: " << wall.error().message << "\n";
    return 2;
  }
  auto script = load_session_script(o.script);
  if (!script) {
    std::cerr << "voltune-head run: " << script.error().message << "\n";
    return 2;
  }
  for (auto& step : script->steps) {
    step.frames = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::lround(step.frames * o.frame_scale)));
  }
  RunOptions run = o.run;
  if (!std::isnan(o.budget_ms)) run.budget_ms = o.budget_ms;
  run.join_timeout = std::chrono::milliseconds(static_cast<long>(o.join_timeout_s * 1000));
  run.wall_path = o.wall;
  run.script_path = o.script;
  return run_session(*wall, *script, run);
}

namespace {

using std::chrono::milliseconds;

volatile std::sig_atomic_t g_stop_signal = 0;
void on_stop_signal(int signal) { g_stop_signal = signal; }

// SIGINT and SIGTERM end the run in order (the summary says so) instead of
// killing it mid-write; the previous handlers come back afterwards.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  static int caught() { return g_stop_signal; }

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

// The files a run writes into its folder.
constexpr const char* kRunFiles[] = {"metrics.jsonl", "summary.json", "wall.png"};

Status prepare_out_dir(const std::string& dir, bool overwrite) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) return make_error("--out " + dir + ": cannot create the folder");
  std::string earlier;
  for (const char* name : kRunFiles) {
    if (fs::exists(fs::path(dir) / name, ec)) earlier += (earlier.empty() ? "" : ", ") + std::string(name);
  }
  if (earlier.empty()) return ok_status();
  if (!overwrite) {
    return make_error("--out " + dir + " holds an earlier run (" + earlier +
                      "): choose another folder or pass --overwrite to replace it");
  }
  for (const char* name : kRunFiles) {
    fs::remove(fs::path(dir) / name, ec);
    if (ec) return make_error("--out " + dir + ": cannot remove " + name + ": " + ec.message());
  }
  return ok_status();
}

struct StepStats {
  std::string name;
  std::uint32_t frames = 0;             // asked for in the script
  std::uint32_t frames_rendered = 0;    // that went out (fewer when the run stopped)
  std::vector<double> wall_time_ms;     // per frame: slowest node's time_ms
  std::vector<double> lock_overhead_ms;
  std::vector<std::string> lost;
  std::vector<std::string> failed;      // "node (frame N): why"
  std::vector<MetricRecord> records;
};

// The cost model's error over the records that carry a prediction:
// |predicted_ms - t| / t with t the time the model predicts (time_ms, else frame_ms).
std::vector<double> prediction_errors(const std::vector<MetricRecord>& records) {
  std::vector<double> out;
  for (const auto& r : records) {
    const double t = r.time_ms ? *r.time_ms : r.frame_ms;
    if (r.predicted_ms && std::isfinite(t) && t > 0.0) out.push_back(std::abs(*r.predicted_ms - t) / t);
  }
  return out;
}

nlohmann::json prediction_json(const std::vector<double>& errors) {
  if (errors.empty()) return nullptr;
  return {{"frames", errors.size()}, {"median", median(errors)}, {"p90", percentile(errors, 90.0)}};
}

nlohmann::json quality_json(const std::vector<MetricRecord>& records) {
  // Pool the tiles' squared errors: mse = 255^2 / 10^(psnr / 10) per tile.
  double sse = 0.0, pixels = 0.0, mssim = 0.0, mssim_area = 0.0;
  bool any = false;
  for (const auto& r : records) {
    if (!r.psnr || !r.mssim) continue;
    any = true;
    const double n = static_cast<double>(r.view.tile.width) * r.view.tile.height;
    const double mse = std::isinf(*r.psnr) ? 0.0 : 255.0 * 255.0 / std::pow(10.0, *r.psnr / 10.0);
    sse += mse * n;
    pixels += n;
    mssim += *r.mssim * n;
    mssim_area += n;
  }
  if (!any) return nullptr;
  const double mse = sse / pixels;
  return {{"psnr", mse == 0.0 ? nlohmann::json("inf") : nlohmann::json(10.0 * std::log10(255.0 * 255.0 / mse))},
          {"mssim", mssim / mssim_area},
          {"mssim_method", "area-weighted tiles"}};
}

// request_frame + poll_frame that gives up when a stop signal arrives.
std::optional<FrameOutcome> run_frame_unless_stopped(WallSession& session, protocol::ImageRequest want,
                                                     std::uint32_t preview_width,
                                                     std::optional<protocol::RefinePass> refine = std::nullopt) {
  session.request_frame(want, preview_width, refine);
  while (StopSignals::caught() == 0) {
    if (auto out = session.poll_frame(milliseconds(100))) return out;
  }
  return std::nullopt;
}

// Writes next to the final name and renames: a reader never sees half a summary.
Status write_summary(const std::string& dir, const nlohmann::json& summary) {
  return write_file_atomically(dir + "/summary.json", summary.dump(2) + "\n");
}

// The assembled wall of the last frame, at the script's wall_image width.
Status write_wall_png(const WallImage& assembled, const SessionScript& script, const std::string& dir) {
  if (assembled.tiles_added() == 0) return ok_status();
  ImageRGBA8 image = assembled.image();
  if (script.wall_image_width && *script.wall_image_width != image.width) {
    const auto h = std::max<std::uint32_t>(
        1, static_cast<std::uint32_t>(std::lround(double(image.height) * *script.wall_image_width / image.width)));
    image = resized(image, *script.wall_image_width, h);
  }
  return write_png(dir + "/wall.png", image);
}

std::vector<std::string> not_live(const WallSession& session) {
  std::vector<std::string> ids;
  for (const auto& n : session.nodes()) {
    if (!n.live) ids.push_back(n.id);
  }
  return ids;
}

// One batch session: the inputs checked, the daemons (--local), the
// session, the steps, then the drain, the wall image and the summary.
class BatchRun {
 public:
  BatchRun(const WallConfig& wall, SessionScript script, const RunOptions& options)
      : wall_(wall), script_(std::move(script)), options_(options), assembled_(wall.wall_width, wall.wall_height) {}

  int run() {
    if (auto rc = prepare()) return *rc;
    if (auto rc = open_session()) return *rc;
    join();
    run_steps();
    finish();
    const Totals t = write_summary_json();
    print(t);
    // The record writer's error was told when it happened; the rest now.
    for (std::size_t i = write_failures_ > 0 ? 1 : 0; i < write_errors_.size(); ++i) {
      std::fprintf(stderr, "voltune-head run: %s\n", write_errors_[i].c_str());
    }
    if (stop_signal_ != 0) return 128 + stop_signal_;
    const bool ok = all_joined_ && !t.any_lost && !step_failed_ && t.records_missing == 0 && write_failures_ == 0 &&
                    write_errors_.empty() && t.records_unrendered == 0 && wall_complete_ && last_frame_ == total_frames_;
    return ok ? 0 : 1;
  }

 private:
  struct Totals {
    std::uint64_t records_missing = 0;     // frame_done came, its record did not
    std::uint64_t records_expected = 0;    // every node, every frame of the script
    std::uint64_t records_unrendered = 0;  // expected, never rendered (no node, a node lost, the run stopped)
    bool any_lost = false, any_failed = false;
  };

  static std::optional<int> fail(const std::string& message, int rc) {
    std::cerr << "voltune-head run: " << message << "\n";
    return rc;
  }

  // Bad input is exit 2, before anything starts.
  std::optional<int> prepare() {
    const std::string where = options_.wall_path.empty() ? "wall '" + wall_.name + "'" : options_.wall_path;
    if (auto s = check_transport_security(wall_, options_.insecure, where); !s) return fail(s.error().message, 2);
    for (const std::string& w : port_warnings(wall_)) {
      std::fprintf(stderr, "voltune-head run: %s\n", w.c_str());
      events_.push_back(w);
    }
    // Checked against the wall's data folders here, before any node is asked.
    auto spec = volume_spec_for_wall(wall_, script_.volume);
    if (!spec) return fail(spec.error().message, 2);
    script_.volume = *spec;
    // Every file the volume's header names must lie in the data folders too.
    auto volume = [&] {
      const VolumeFileScope scope(wall_.data_dirs, volume_byte_limit(wall_));
      return load_volume(script_.volume);
    }();
    if (!volume) return fail(volume.error().message, 2);
    box_ = centred_box(volume->extent());  // only its box is needed here
    if (auto s = prepare_out_dir(options_.out_dir, options_.overwrite); !s) return fail(s.error().message, 2);
    auto control = RunControl::create(script_, wall_, options_.budget_ms, options_.controller);
    if (!control) return fail(control.error().message, 2);
    control_ = std::move(control).value();
    auto writer = RecordWriter::open(options_.out_dir + "/metrics.jsonl");
    if (!writer) return fail(writer.error().message, 2);
    writer_ = std::make_unique<RecordWriter>(std::move(writer).value());
    for (const auto& step : script_.steps) total_frames_ += step.frames;
    if (auto s = prepare_plot(); !s) return fail(s.error().message, 2);
    if (auto s = check_states(); !s) return fail(s.error().message, 2);
    return std::nullopt;
  }

  // Every state the script will send, checked as the daemons will check it
  // (a transfer function or camera they refuse would only show as a wait).
  Status check_states() const {
    protocol::State state = first_state();
    if (auto s = WallSession::check_state(state); !s) return make_error(options_.script_path + ": " + s.error().message);
    std::vector<OrbitSpec> path = {script_.camera};
    for (std::size_t i = 0; i < script_.steps.size(); ++i) {
      const SessionStep& step = script_.steps[i];
      const std::string at = options_.script_path + ": steps[" + std::to_string(i) + "]";
      if (step.transfer_function) {
        state.transfer_function = *step.transfer_function;
        if (auto s = WallSession::check_state(state); !s) return make_error(at + ".transfer_function: " + s.error().message);
      }
      if (step.camera_given) path = step.camera_path;
      for (std::uint32_t f = 0; f < step.frames; ++f) {
        const double t = step.frames > 1 ? static_cast<double>(f) / (step.frames - 1) : 0.0;
        if (auto s = protocol::check_camera(camera_at(interpolate(path, t), box_)); !s) {
          return make_error(at + ": the camera of frame " + std::to_string(f + 1) + ": " + s.error().message);
        }
      }
    }
    return ok_status();
  }

  protocol::State first_state() const {
    protocol::State state;
    state.camera = camera_at(script_.camera, box_);
    state.params = script_.params;
    state.transfer_function = script_.transfer_function;
    state.volume = script_.volume;
    state.reference_params = script_.reference_params;
    return state;
  }

  // plot_on / plot_rect: the ids must be the wall's; the plot's model shows
  // the nodes in the wall's order, as the GUI does.
  Status prepare_plot() {
    const auto check = [&](const std::vector<std::string>& ids, const std::string& at) -> Status {
      for (const std::string& id : ids) {
        if (std::none_of(wall_.nodes.begin(), wall_.nodes.end(), [&](const NodeConfig& n) { return n.id == id; })) {
          return make_error(at + ": no node '" + id + "' in the wall");
        }
      }
      return ok_status();
    };
    if (auto s = check(script_.plot_on, "plot_on"); !s) return s;
    for (std::size_t i = 0; i < script_.steps.size(); ++i) {
      if (!script_.steps[i].plot_on) continue;
      if (auto s = check(*script_.steps[i].plot_on, "steps[" + std::to_string(i) + "].plot_on"); !s) return s;
    }
    plot_place_ = pcp::default_placement(wall_.wall_width, wall_.wall_height);
    if (script_.plot_rect) {
      plot_place_.x = script_.plot_rect->x;
      plot_place_.y = script_.plot_rect->y;
      plot_place_.width = script_.plot_rect->width;
      plot_place_.height = script_.plot_rect->height;
    }
    plot_place_.opacity = script_.plot_opacity;
    std::vector<std::string> ids;
    for (const NodeConfig& n : wall_.nodes) ids.push_back(n.id);
    plot_.set_nodes(ids);
    plot_on_ = script_.plot_on;
    return ok_status();
  }

  // The plot on the wall's plot_on nodes before a frame, when records came
  // in or the list changed since the last one sent.
  void send_plot() {
    if (!plot_dirty_ || (plot_on_.empty() && !plot_shown_)) return;
    pcp::OverlayPlacement place = plot_place_;
    place.visible = !plot_on_.empty();
    if (auto s = session_->set_overlay(plot_on_, pcp::make_plot_overlay(plot_, place)); !s) {
      events_.push_back(s.error().message);
    }
    plot_shown_ = !plot_on_.empty();
    plot_dirty_ = false;
  }

  std::optional<int> open_session() {
    if (options_.local) {
      LocalWallOptions lo;
      lo.log_dir = options_.out_dir + "/logs";
      if (options_.insecure) lo.extra_args.push_back("--insecure");
      auto started = LocalWall::start(options_.wall_path, wall_, lo);
      if (!started) {
        remove_if_empty(options_.out_dir + "/metrics.jsonl");
        return fail(started.error().message, 1);
      }
      local_ = std::move(started).value();
      std::fprintf(stderr, "[voltune-head] started %zu display daemons here (logs in %s)\n", wall_.nodes.size(),
                   lo.log_dir.c_str());
    }
    SessionSinks sinks;
    sinks.record = [this](const MetricRecord& r) {
      ++records_received_;
      if (auto s = writer_->append(r); !s) {
        // A full disk: what follows would be lost too. The run stops here.
        if (write_failures_++ == 0) {
          write_errors_.push_back(s.error().message + "; the run stops");
          events_.push_back(write_errors_.back());
          std::fprintf(stderr, "voltune-head run: %s\n", write_errors_.back().c_str());
          step_failed_ = true;
        }
      }
      if (current_ != nullptr) current_->records.push_back(r);
      if (control_) control_->observe(r);
      if (!plot_on_.empty() || plot_shown_) {
        plot_.add(r);
        plot_dirty_ = true;
      }
    };
    sinks.tile_image = [this](const protocol::TileImage& image) {
      if (image.kind == protocol::ImageKind::Full && image.frame_id == image_frame_) {
        if (auto s = assembled_.add(wall_, image); !s) events_.push_back(image.node + ": " + s.error().message);
      }
    };
    sinks.log = [this](const std::string& node, const std::string& event) {
      std::fprintf(stderr, "[voltune-head] %s: %s\n", node.c_str(), event.c_str());
      // The summary keeps the first thousand; stderr has them all.
      if (++events_logged_ <= 1000) events_.push_back(node + ": " + event);
    };
    auto opened = WallSession::open(wall_, sinks, {options_.insecure});
    if (!opened) {  // e.g. another head holds the ports
      remove_if_empty(options_.out_dir + "/metrics.jsonl");
      return fail(opened.error().message, 1);
    }
    session_ = std::move(opened).value();
    return std::nullopt;
  }

  void join() {
    (void)session_->set_state(first_state());  // check_states() took it
    all_joined_ = session_->wait_for_nodes(options_.join_timeout);
    never_joined_ = not_live(*session_);
    if (!all_joined_) {
      join_problems_ = session_->join_problems();
      for (const std::string& p : join_problems_) std::fprintf(stderr, "voltune-head run: %s\n", p.c_str());
      const std::string hint = never_joined_hint(never_joined_, options_.wall_path);
      std::fprintf(stderr, "voltune-head run: %s\n", hint.c_str());
      events_.push_back(hint);
    }
  }

  // A state the checks let through but the session refuses ends the run.
  bool send_state(const protocol::State& state) {
    if (auto s = session_->set_state(state); !s) {
      events_.push_back("state not sent: " + s.error().message);
      std::fprintf(stderr, "voltune-head run: state not sent: %s\n", s.error().message.c_str());
      step_failed_ = true;
      return false;
    }
    return true;
  }

  void run_steps() {
    steps_.reserve(script_.steps.size());
    RenderParams params = script_.params;
    std::vector<OrbitSpec> path = {script_.camera};
    // No node at all: nothing to run (the summary says which never joined).
    for (std::size_t i = 0; session_->live_nodes() > 0 && i < script_.steps.size() && !step_failed_; ++i) {
      const SessionStep& step = script_.steps[i];
      steps_.push_back({step.name, step.frames, 0, {}, {}, {}, {}, {}});
      current_ = &steps_.back();
      auto p = apply_params(params, step.params_override, "steps[" + std::to_string(i) + "].params");
      if (!p) {  // load_session_script checked every step already
        events_.push_back(p.error().message);
        step_failed_ = true;
        break;
      }
      params = *p;
      if (control_) control_->begin_step(i, step);
      if (step.plot_on) {
        plot_on_ = *step.plot_on;
        plot_dirty_ = true;
      }
      if (step.camera_given) path = step.camera_path;
      if (step.transfer_function) {
        protocol::State next = session_->state();
        next.transfer_function = *step.transfer_function;
        if (!send_state(next)) break;
      }
      for (std::uint32_t f = 0; f < step.frames && StopSignals::caught() == 0 && !step_failed_; ++f) {
        const double t = step.frames > 1 ? static_cast<double>(f) / (step.frames - 1) : 0.0;
        if (!run_frame(step, f, camera_at(interpolate(path, t), box_), params)) break;
      }
      std::fprintf(stderr, "[voltune-head] step %zu/%zu '%s': %u of %u frames\n", i + 1, script_.steps.size(),
                   step.name.c_str(), current_->frames_rendered, step.frames);
      if (StopSignals::caught() != 0) break;
    }
  }

  // One frame of the current step; false when the run stops.
  bool run_frame(const SessionStep& step, std::uint32_t f, const Camera& camera, const RenderParams& params) {
    protocol::State next = session_->state();
    next.camera = camera;
    // Under a budget the controller sets the knobs it controls; at rest,
    // with refine_at_rest, the frame is a refinement pass instead.
    std::optional<protocol::RefinePass> refine;
    if (control_) {
      const auto plan = control_->plan(params, camera, next.transfer_function, next.reference_params, *session_);
      next.params = plan.params;
      refine = plan.refine;
    } else {
      next.params = params;
    }
    if (!send_state(next)) return false;
    if (session_->live_nodes() == 0) {
      // Every node is gone: frames now would render nothing and count nothing.
      const std::string why = "no node is live at frame " + std::to_string(session_->next_frame_id()) + " of step '" +
                              step.name + "': the run stops";
      events_.push_back(why);
      std::fprintf(stderr, "voltune-head run: %s\n", why.c_str());
      for (const std::string& p : session_->join_problems()) std::fprintf(stderr, "voltune-head run: %s\n", p.c_str());
      step_failed_ = true;
      return false;
    }
    if ((f == 0 && step.capture_reference) || step.reference_every_frame) {
      session_->command(protocol::CommandKind::CaptureReference);
    }
    if (control_) control_->frame_asked(session_->next_frame_id(), session_->live_nodes());
    const bool last = ++frames_done_ == total_frames_;
    if (last) image_frame_ = session_->next_frame_id();
    const std::uint32_t preview = script_.preview_width;
    const auto want = last ? protocol::ImageRequest::Full
                           : preview > 0 ? protocol::ImageRequest::Preview : protocol::ImageRequest::None;
    send_plot();
    const auto out = run_frame_unless_stopped(*session_, want, preview > 0 ? preview : 256, refine);
    if (!out) return false;
    if (control_) control_->frame_done(out->frame_id);
    ++current_->frames_rendered;
    current_->lock_overhead_ms.push_back(out->lock_overhead_ms);
    current_->wall_time_ms.push_back(out->slowest_node_ms);
    for (const auto& id : out->lost) current_->lost.push_back(id + " (frame " + std::to_string(out->frame_id) + ")");
    for (const auto& [id, why] : out->failed) {
      current_->failed.push_back(id + " (frame " + std::to_string(out->frame_id) + "): " + why);
      std::fprintf(stderr, "voltune-head run: step '%s': node %s cannot render frame %llu: %s\n", step.name.c_str(),
                   id.c_str(), static_cast<unsigned long long>(out->frame_id), why.c_str());
    }
    // A node that cannot render leaves the wall's picture incomplete: the
    // rest of the script would measure nothing true.
    if (!out->failed.empty()) step_failed_ = true;
    // The controller chooses the next frame from this frame's records.
    if (control_ && control_->active()) (void)session_->drain_records(out->frame_id, milliseconds(10'000));
    return !step_failed_;
  }

  void finish() {
    stop_signal_ = StopSignals::caught();
    last_frame_ = session_->next_frame_id() - 1;
    missing_ = session_->drain_records(last_frame_, milliseconds(stop_signal_ != 0 ? 2'000 : 15'000));
    session_->pump(milliseconds(200));  // the last tile images
    current_ = nullptr;
    if (options_.quit_nodes || options_.local) session_->command(protocol::CommandKind::Quit);
    wall_complete_ = assembled_.complete();
    if (auto s = write_wall_png(assembled_, script_, options_.out_dir); !s) {
      events_.push_back(s.error().message);
      write_errors_.push_back(s.error().message);
    }
  }

  Totals write_summary_json() {
    Totals t;
    nlohmann::json summary;
    summary["wall"] = wall_.name;
    summary["session"] = session_->session_id();
    summary["volume"] = script_.volume;
    summary["frames"] = last_frame_;
    summary["frames_in_script"] = total_frames_;
    summary["interrupted"] =
        stop_signal_ != 0 ? nlohmann::json(stop_signal_ == SIGINT ? "SIGINT" : "SIGTERM") : nlohmann::json(nullptr);
    summary["all_nodes_joined"] = all_joined_;
    summary["never_joined"] = never_joined_;
    summary["join_problems"] = join_problems_;
    t.records_missing = missing_.size() + session_->records_expired();
    t.records_expected = total_frames_ * wall_.nodes.size();
    const std::uint64_t accounted = records_received_ + t.records_missing;
    t.records_unrendered = t.records_expected > accounted ? t.records_expected - accounted : 0;
    summary["records_missing"] = t.records_missing;
    summary["records_expected"] = t.records_expected;
    summary["records_received"] = records_received_;
    summary["records_never_rendered"] = t.records_unrendered;
    summary["record_write_failures"] = write_failures_;
    summary["wall_image_complete"] = wall_complete_;
    std::vector<double> all_overhead;
    std::size_t steps_json_index = 0;
    for (const auto& st : steps_) {
      all_overhead.insert(all_overhead.end(), st.lock_overhead_ms.begin(), st.lock_overhead_ms.end());
      t.any_lost = t.any_lost || !st.lost.empty();
      t.any_failed = t.any_failed || !st.failed.empty();
      summary["steps"].push_back({{"name", st.name},
                                  {"frames", st.frames},
                                  {"frames_rendered", st.frames_rendered},
                                  {"wall_time_ms_median", median(st.wall_time_ms)},
                                  {"lock_overhead_ms_median", median(st.lock_overhead_ms)},
                                  {"lock_overhead_ms_p99", percentile(st.lock_overhead_ms, 99.0)},
                                  {"records", st.records.size()},
                                  {"quality", quality_json(st.records)},
                                  {"prediction_error", prediction_json(prediction_errors(st.records))},
                                  {"control", control_ ? control_->step_json(steps_json_index++) : nlohmann::json(nullptr)},
                                  {"lost", st.lost},
                                  {"failed", st.failed}});
    }
    summary["lock_overhead_ms"] = {{"median", median(all_overhead)}, {"p99", percentile(all_overhead, 99.0)}};
    summary["prediction_error"] = prediction_json(all_prediction_errors());
    summary["control"] = control_ ? control_->summary_json() : nlohmann::json(nullptr);
    summary["refinement"] = control_ ? control_->refine_json() : nlohmann::json(nullptr);
    for (const auto& n : session_->nodes()) {
      summary["nodes"].push_back({{"id", n.id},
                                  {"live", n.live},
                                  {"device", n.device},
                                  {"times_lost", n.times_lost},
                                  {"rejoined", n.rejoined},
                                  {"last_frame_done", n.last_frame_done},
                                  {"frames_failed", n.frames_failed},
                                  {"last_error", n.last_error},
                                  {"rejected", n.rejected.to_json()}});
      t.any_lost = t.any_lost || n.times_lost > 0;
    }
    summary["unattributed_rejections"] = session_->unattributed_rejections().to_json();
    summary["events"] = events_;
    if (auto s = write_summary(options_.out_dir, summary); !s) write_errors_.push_back(s.error().message);
    return t;
  }

  std::vector<double> all_prediction_errors() const {
    std::vector<double> all;
    for (const auto& st : steps_) {
      const auto e = prediction_errors(st.records);
      all.insert(all.end(), e.begin(), e.end());
    }
    return all;
  }

  void print(const Totals& t) const {
    std::printf("voltune-head: %s, %llu frames on %zu nodes -> %s/{metrics.jsonl,wall.png,summary.json}\n",
                wall_.name.c_str(), static_cast<unsigned long long>(last_frame_), wall_.nodes.size(),
                options_.out_dir.c_str());
    std::printf("| step | frames | wall time_ms (median) | lock overhead ms (median / p99) | lost | failed |\n"
                "|---|---|---|---|---|---|\n");
    for (const auto& st : steps_) {
      std::printf("| %s | %u | %.2f | %.2f / %.2f | %zu | %zu |\n", st.name.c_str(), st.frames_rendered,
                  median(st.wall_time_ms), median(st.lock_overhead_ms), percentile(st.lock_overhead_ms, 99.0),
                  st.lost.size(), st.failed.size());
    }
    std::string nj;
    for (const auto& id : never_joined_) nj += (nj.empty() ? "" : ", ") + id;
    // Records of frames no node rendered are not "missing": they never were.
    std::printf("records: %llu of %llu; records missing: %llu; never rendered: %llu; nodes lost: %s; never joined: %s; "
                "frames failed: %s\n",
                static_cast<unsigned long long>(records_received_), static_cast<unsigned long long>(t.records_expected),
                static_cast<unsigned long long>(t.records_missing), static_cast<unsigned long long>(t.records_unrendered),
                t.any_lost ? "yes" : "no", nj.empty() ? "none" : nj.c_str(), t.any_failed ? "yes" : "no");
    if (const auto e = all_prediction_errors(); !e.empty()) {
      std::printf("cost model: %zu records predicted; |predicted - time| / time: median %.1f %%, p90 %.1f %%\n",
                  e.size(), 100.0 * median(e), 100.0 * percentile(e, 90.0));
    }
    if (control_) std::printf("%s\n", control_->summary_line().c_str());
    if (control_ && !control_->refine_line().empty()) std::printf("%s\n", control_->refine_line().c_str());
    if (stop_signal_ != 0) {
      std::printf("stopped by %s after %llu of %llu frames\n", stop_signal_ == SIGINT ? "SIGINT" : "SIGTERM",
                  static_cast<unsigned long long>(last_frame_), static_cast<unsigned long long>(total_frames_));
    }
  }

  const WallConfig& wall_;
  SessionScript script_;
  const RunOptions& options_;
  Box box_;
  std::unique_ptr<RecordWriter> writer_;
  std::unique_ptr<LocalWall> local_;
  std::unique_ptr<WallSession> session_;
  std::unique_ptr<RunControl> control_;  // with a budget_ms: the live controller
  // The plot on the wall (plot_on): its model, where it goes, to whom.
  pcp::PcpModel plot_;
  pcp::OverlayPlacement plot_place_;
  std::vector<std::string> plot_on_;
  bool plot_dirty_ = true, plot_shown_ = false;
  WallImage assembled_;
  std::uint64_t image_frame_ = 0;  // the frame whose full tiles make wall.png
  std::vector<StepStats> steps_;
  StepStats* current_ = nullptr;   // the step records go to
  std::vector<std::string> events_;
  std::size_t events_logged_ = 0;
  std::uint64_t write_failures_ = 0;
  std::vector<std::string> write_errors_;  // files the run could not write, each with why
  std::uint64_t records_received_ = 0;
  std::uint64_t total_frames_ = 0, frames_done_ = 0, last_frame_ = 0;
  bool all_joined_ = false, step_failed_ = false, wall_complete_ = false;
  std::vector<std::string> never_joined_;
  std::vector<std::string> join_problems_;
  std::vector<std::pair<std::string, std::uint64_t>> missing_;
  int stop_signal_ = 0;
};

}  // namespace

int run_session(const WallConfig& wall, const SessionScript& script, const RunOptions& options) {
  StopSignals signals;
  return BatchRun(wall, script, options).run();
}

}  // namespace voltune
