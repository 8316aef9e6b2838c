#pragma once
// The GUI's side of the wall: a WallSession on a thread of its own, so the
// GUI thread never waits on a socket, never parses a message and never
// decodes a picture. The wall thread receives (records are queued for the
// GUI thread, preview tiles decoded into the canvas) and, when the frame lock
// is free, sends the newest wanted state once (however many camera or
// parameter events came in meanwhile: they are coalesced, never queued) and
// requests the next frame with a preview. So the wall renders at the pace it
// can take and the view never lags the input by more than one frame.
//
// Every public function is for the GUI thread. update() is where the two
// threads meet: it hands over the wanted state and takes the records, the
// node states and the figures, in microseconds.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/image.hpp"
#include "common/metric_record.hpp"
#include "common/plot_overlay.hpp"
#include "common/protocol.hpp"
#include "common/result.hpp"
#include "common/wall_config.hpp"
#include "head/gui/preview_canvas.hpp"
#include "head/gui/reference_landing.hpp"
#include "head/pcp/model.hpp"
#include "head/study/sweep_wall.hpp"
#include "head/wall/run_control.hpp"
#include "head/wall/session.hpp"

namespace voltune::gui {

// What the GUI knows about a node, as of the last update().
struct NodeView {
  std::string id;
  bool live = false, joined = false;
  std::uint64_t times_lost = 0, rejected = 0;
  std::string device, variant, last_error;
  std::uint64_t last_record_frame = 0, last_preview_frame = 0;
  double frame_ms = 0.0;                 // of its latest record
  std::optional<double> time_ms, psnr;   // of its latest record
  bool slow = false;  // latest frame_ms over 1.5x the median of the live nodes (and 5 ms more)
  // Refinement at rest, of its latest record: pass refine_pass of refine_passes (empty: not refining).
  std::optional<std::uint64_t> refine_pass, refine_passes;
  bool reference_pending = false;  // its latest record waits for the reference of its TF
};

// "Tune to budget" (issue 15.4): the offline tuner on the current view, run
// on the wall thread; what the GUI shows of it.
struct TuneStatus {
  bool running = false;
  std::string progress;             // the phase and setting just measured
  std::size_t evaluations = 0, estimated_evaluations = 0;
  std::uint64_t frames = 0;
  std::uint64_t finished = 0;       // tunes finished so far: a new value is a new result
  bool found = false, feasible = false, verified = false, cancelled = false;
  RenderParams choice;              // found: the tuner's choice
  double worst_time_ms = 0.0, worst_mssim = 0.0, reference_ms = 0.0;
  std::string note, error;
};

struct WallStats {
  std::uint64_t frames_requested = 0;
  std::uint64_t frames_done = 0;           // outcomes of the frame lock
  std::uint64_t full_frames = 0;           // outcomes every node of the wall took part in
  std::uint64_t last_frame_id = 0;         // of the last outcome
  double wall_ms = 0.0;                    // last outcome: slowest node's frame_ms
  double lock_ms = 0.0, lock_overhead_ms = 0.0;
  double wall_fps = 0.0;                   // outcomes per second over the last ~2 s
  std::uint64_t state_broadcasts = 0;      // set_state calls
  std::uint64_t input_events = 0;          // changes asked for
  unsigned last_coalesced = 0;             // changes folded into the last broadcast
  // Hold budget: the setting the controller chose for the last frame asked.
  std::optional<double> held_budget_ms;
  double held_sample_dist = 0.0, held_image_factor = 0.0;
  // Refinement at rest (while a budget is held): the last pass asked, and
  // whether every pass of this rest was rendered (the wall then idles).
  std::optional<protocol::RefinePass> refine_pass;
  bool refined = false;
};

// The wall preview as of the last update() (the picture itself: take_preview).
struct PreviewState {
  std::vector<std::uint64_t> node_frames;  // frame of each node's latest tile, 0 = none
  std::uint64_t tiles_added = 0;
  bool changed = false;                    // the picture changed since the last take_preview()
};

// Time the GUI thread spent in the last update(), in milliseconds, and what
// the wall thread spent since the update before (it does not hold the GUI up).
struct LinkTimings {
  double update_ms = 0.0;   // GUI thread: the whole hand-over
  double records_ms = 0.0;  // GUI thread, of which: records into the plot and the store
  std::size_t records = 0;  // records handed over
  double wall_thread_cpu_ms = 0.0;    // wall thread: CPU time (receiving, parsing, tiles; not its waits)
  double wall_thread_tiles_ms = 0.0;  // wall thread, of which (CPU): decoding and placing preview tiles
};

class WallLink {
 public:
  // Binds the session's sockets, publishes the first state, starts the wall thread.
  static Result<std::unique_ptr<WallLink>> open(const WallConfig& wall, const protocol::State& initial,
                                                pcp::PcpModel& model, std::uint32_t preview_width,
                                                bool insecure = false);
  // Stops the wall thread (a quit asked for is sent first).
  ~WallLink();
  WallLink(const WallLink&) = delete;
  WallLink& operator=(const WallLink&) = delete;

  // The hand-over, once per GUI frame; never waits for the wall. Returns the
  // ids of the frames the wall thread requested since the last call.
  std::vector<std::uint64_t> update(std::uint32_t preview_width);

  // --- what the user wants (coalesced until the lock is free)
  void set_camera(const Camera& camera, unsigned events = 1);
  void set_params(const RenderParams& params);
  void set_transfer_function(const TransferFunction& tf);
  const protocol::State& wanted() const { return wanted_; }
  bool change_pending() const;  // a change not yet broadcast
  void capture_reference();     // sent with the next frame
  // The plot on the wall's `nodes` (WallSession::set_overlay), sent before
  // the next frame request; a newer call replaces one not yet sent.
  void set_overlay(std::vector<std::string> nodes, PlotOverlay overlay);
  // Hold a frame budget (issue 15): the voltune controller (common/
  // budget_controller.hpp, as `run` drives it) picks sampleDist and
  // imageFactor of every frame for the slowest node's time; nullopt: the
  // user's parameters again. An out-of-range budget is an error.
  Status set_budget(std::optional<double> budget_ms);
  // Tune to budget: the tuner (head/study/tuner.hpp, default grid) on the
  // current view and parameters under `budget_ms`, on the wall thread (its
  // own frames; a held budget pauses meanwhile and holds again after). The result comes back in
  // tune_status(); the GUI then sets the choice. cancel_tune(): stop after
  // the current measurement (the result has the best so far).
  void start_tune(double budget_ms);
  void cancel_tune();
  const TuneStatus& tune_status() const { return tune_; }
  // While a budget is held and nothing changes, refine towards the reference
  // (RunControl::plan); once refined, no frames are asked until a change.
  void set_refine_at_rest(bool on);
  void clear_measurements();    // command clear: the nodes drop their references
  void set_paused(bool paused);
  void quit_nodes();

  // --- what came back (as of the last update())
  const std::vector<NodeView>& nodes() const { return nodes_; }
  const WallStats& stats() const { return stats_; }
  const LinkTimings& timings() const { return timings_; }
  const PreviewState& preview() const { return preview_; }
  // The newest frame whose records the plot has (records of a wall frame are
  // handed to the plot together, once all are in or 1 s after the first).
  std::uint64_t plot_frame() const { return plot_frame_; }
  // Copies the picture into `out` when it changed since the last copy.
  bool take_preview(ImageRGBA8& out);
  const WallConfig& wall() const { return wall_; }
  // The stored record of a node and frame (the last few frames per node).
  const MetricRecord* record(const std::string& node, std::uint64_t frame_id) const;
  std::vector<MetricRecord> records_of_frame(std::uint64_t frame_id) const;
  // Reference capture: the first frame rendered after the command, and how
  // many nodes have reported quality metrics since.
  std::optional<std::uint64_t> reference_frame() const { return reference_frame_; }
  std::size_t nodes_with_reference() const;
  // Nodes whose latest record waits for the reference of its TF (rendered in
  // the background after a TF edit; docs/metrics.md).
  std::size_t nodes_reference_pending() const;
  // How quality came back on the plot after each TF edit, per node.
  const ReferenceLanding& reference_landing() const { return landing_; }
  // Lost, rejoined, errors: the newest last.
  const std::deque<std::string>& events() const { return events_; }

 private:
  WallLink(const WallConfig& wall, pcp::PcpModel& model, std::uint32_t preview_width);
  void run();  // the wall thread
  void on_record(const MetricRecord& record);
  void on_tile(const protocol::TileImage& tile);
  void on_log(const std::string& node, const std::string& event);
  void on_outcome(const FrameOutcome& outcome);
  void refresh_nodes();
  void store(const MetricRecord& record);

  const WallConfig wall_;
  pcp::PcpModel& model_;  // GUI thread only

  // Wall thread only.
  std::unique_ptr<WallSession> session_;
  std::deque<std::chrono::steady_clock::time_point> outcome_times_;

  // Shared, under mutex_.
  mutable std::mutex mutex_;
  protocol::State wanted_shared_;
  bool dirty_ = false;
  unsigned pending_events_ = 0;
  bool capture_pending_ = false, clear_pending_ = false, quit_pending_ = false;
  std::optional<std::pair<std::vector<std::string>, PlotOverlay>> overlay_pending_;
  std::optional<std::optional<double>> budget_pending_;  // a hold-budget change not yet taken
  std::optional<double> held_budget_;                    // the budget held (as the GUI set it)
  bool refine_at_rest_ = true;                           // under the mutex; copied to control_ each turn
  std::optional<double> tune_pending_;                   // a tune asked for, not yet started
  bool tune_cancel_ = false;
  TuneStatus tune_shared_, tune_;                        // wall thread's / GUI thread's copy
  sweep::WallMeasurer* measurer_ = nullptr;              // wall thread: while tuning, gets every record
  void run_tune(double budget_ms);                       // wall thread
  std::unique_ptr<RunControl> control_;                  // wall thread only: while a budget is held
  bool paused_ = false, stop_ = false;
  std::uint32_t preview_width_ = 256;
  PreviewCanvas canvas_;
  bool canvas_changed_ = true;
  std::vector<MetricRecord> inbox_;
  std::vector<std::uint64_t> requested_;
  std::vector<NodeView> nodes_shared_;
  WallStats stats_shared_;
  std::optional<std::uint64_t> reference_frame_shared_;
  std::deque<std::string> events_shared_;
  double thread_cpu_ms_ = 0.0, tiles_ms_ = 0.0;

  // GUI thread copies.
  protocol::State wanted_;
  std::vector<NodeView> nodes_;
  WallStats stats_;
  LinkTimings timings_;
  PreviewState preview_;
  std::optional<std::uint64_t> reference_frame_;
  std::deque<std::string> events_;
  std::vector<std::deque<MetricRecord>> records_;  // per node, oldest first
  std::vector<MetricRecord> held_;                 // received, not yet in the plot
  std::uint64_t plot_frame_ = 0;
  ReferenceLanding landing_;
  std::chrono::steady_clock::time_point held_since_{};

  std::thread thread_;
};

}  // namespace voltune::gui
