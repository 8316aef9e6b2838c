#include "head/gui/wall_link.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>

#include "common/statistics.hpp"
#include "head/study/tune_wall.hpp"

namespace voltune::gui {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
// CPU time of the calling thread (not its waits).
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1000.0 + static_cast<double>(ts.tv_nsec) / 1e6;
}
constexpr std::size_t kMaxEvents = 200;
// How long the wall thread waits on the sockets per turn while no frame is
// out (no node yet, or paused): what a command waits at most then.
constexpr std::chrono::milliseconds kTurn{4};
// While a frame is out: poll_frame returns the moment it is done, and a
// changed state could not go out before anyway. (poll_frame spins through the
// last part-millisecond of its timeout, so a short timeout would busy-wait.)
constexpr std::chrono::milliseconds kFrameTurn{40};
}  // namespace

WallLink::WallLink(const WallConfig& wall, pcp::PcpModel& model, std::uint32_t preview_width)
    : wall_(wall), model_(model), preview_width_(preview_width), canvas_(wall_, preview_width),
      records_(wall.nodes.size()) {
  for (const auto& n : wall_.nodes) {
    NodeView v;
    v.id = n.id;
    nodes_shared_.push_back(v);
  }
  nodes_ = nodes_shared_;
  preview_.node_frames.assign(wall_.nodes.size(), 0);
}

Result<std::unique_ptr<WallLink>> WallLink::open(const WallConfig& wall, const protocol::State& initial,
                                                 pcp::PcpModel& model, std::uint32_t preview_width, bool insecure) {
  auto link = std::unique_ptr<WallLink>(new WallLink(wall, model, preview_width));
  WallLink* self = link.get();
  SessionSinks sinks;
  sinks.record = [self](const MetricRecord& r) { self->on_record(r); };
  sinks.tile_image = [self](const protocol::TileImage& t) { self->on_tile(t); };
  sinks.log = [self](const std::string& node, const std::string& event) { self->on_log(node, event); };
  auto session = WallSession::open(link->wall_, std::move(sinks), {insecure});
  if (!session) return session.error();
  link->session_ = std::move(session).value();
  std::vector<std::string> ids;
  for (const auto& n : wall.nodes) ids.push_back(n.id);
  model.set_nodes(ids);
  link->wanted_ = initial;
  link->wanted_shared_ = initial;
  if (auto s = link->session_->set_state(initial); !s) return s.error();
  link->stats_shared_.state_broadcasts = 1;
  link->thread_ = std::thread([self] { self->run(); });
  return link;
}

WallLink::~WallLink() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  if (thread_.joinable()) thread_.join();
}

// ---- wall thread ------------------------------------------------------------

void WallLink::on_record(const MetricRecord& r) {
  if (control_) control_->observe(r);  // the wall thread, as the session's sink
  if (measurer_ != nullptr) measurer_->on_record(r);  // a tune's frames
  std::lock_guard lock(mutex_);
  inbox_.push_back(r);
  for (std::size_t i = 0; i < wall_.nodes.size(); ++i) {
    if (wall_.nodes[i].id != r.node) continue;
    NodeView& v = nodes_shared_[i];
    if (r.frame_id >= v.last_record_frame) {
      v.last_record_frame = r.frame_id;
      v.variant = r.variant;
      v.frame_ms = r.frame_ms;
      v.time_ms = r.time_ms;
      v.psnr = r.psnr;
      v.refine_pass = r.refine_pass;
      v.refine_passes = r.refine_passes;
      v.reference_pending = r.reference_pending;
      if (!r.device.empty()) v.device = r.device;
    }
  }
}

void WallLink::on_tile(const protocol::TileImage& tile) {
  if (tile.kind != protocol::ImageKind::Preview) return;
  const double t0 = thread_cpu_ms();
  // Decode outside the lock: the GUI thread's hand-over never waits for a PNG.
  protocol::TileImage raw;
  const protocol::TileImage* placed = &tile;
  if (tile.encoding == protocol::ImageEncoding::PngBase64) {
    auto png = decode_png(tile.data, "tile image of " + tile.node, std::uint64_t{tile.width} * tile.height);
    if (png) {
      raw.node = tile.node;
      raw.frame_id = tile.frame_id;
      raw.kind = tile.kind;
      raw.width = png->width;
      raw.height = png->height;
      raw.encoding = protocol::ImageEncoding::Rgba8Base64;
      raw.data = std::move(png->pixels);
      placed = &raw;
    }
  }
  std::lock_guard lock(mutex_);
  if (auto s = canvas_.add(*placed); !s) {
    events_shared_.push_back(tile.node + ": preview: " + s.error().message);
  } else {
    canvas_changed_ = true;
  }
  tiles_ms_ += thread_cpu_ms() - t0;
}

void WallLink::on_log(const std::string& node, const std::string& event) {
  std::lock_guard lock(mutex_);
  events_shared_.push_back(node + ": " + event);
  while (events_shared_.size() > kMaxEvents) events_shared_.pop_front();
}

void WallLink::on_outcome(const FrameOutcome& out) {
  if (control_) control_->frame_done(out.frame_id);
  const auto now = Clock::now();
  outcome_times_.push_back(now);
  while (outcome_times_.size() > 2 && now - outcome_times_.front() > std::chrono::seconds(2)) outcome_times_.pop_front();
  std::lock_guard lock(mutex_);
  WallStats& st = stats_shared_;
  ++st.frames_done;
  if (out.done.size() == wall_.nodes.size()) ++st.full_frames;
  st.last_frame_id = out.frame_id;
  st.wall_ms = out.slowest_node_ms;
  st.lock_ms = out.lock_ms;
  st.lock_overhead_ms = out.lock_overhead_ms;
  if (outcome_times_.size() >= 2) {
    const double span = std::chrono::duration<double>(outcome_times_.back() - outcome_times_.front()).count();
    st.wall_fps = span > 0.0 ? static_cast<double>(outcome_times_.size() - 1) / span : 0.0;
  }
  for (const auto& id : out.lost) events_shared_.push_back(id + ": left the frame lock at frame " + std::to_string(out.frame_id));
}

void WallLink::refresh_nodes() {
  const auto& states = session_->nodes();
  std::lock_guard lock(mutex_);
  std::vector<double> live_ms;
  for (std::size_t i = 0; i < nodes_shared_.size() && i < states.size(); ++i) {
    NodeView& v = nodes_shared_[i];
    const NodeState& s = states[i];
    v.live = s.live;
    v.joined = s.joined;
    v.times_lost = s.times_lost;
    v.rejected = s.rejected.rejected();
    if (!s.device.empty()) v.device = s.device;
    v.last_error = s.last_error;
    v.last_preview_frame = canvas_.node_frame(i);
    if (v.live && v.last_record_frame > 0) live_ms.push_back(v.frame_ms);
  }
  const double med = live_ms.size() >= 2 ? median(live_ms) : 0.0;
  for (auto& v : nodes_shared_) v.slow = live_ms.size() >= 2 && v.live && v.frame_ms > 1.5 * med && v.frame_ms > med + 5.0;
}

void WallLink::run() {
  double cpu_before = thread_cpu_ms();
  while (true) {
    // What the GUI wants now.
    bool stop = false, quit = false, clear = false, paused = false;
    std::uint32_t width = 256;
    {
      std::lock_guard lock(mutex_);
      stop = stop_;
      quit = std::exchange(quit_pending_, false);
      clear = std::exchange(clear_pending_, false);
      paused = paused_;
      width = preview_width_;
      canvas_.set_width(width);
    }
    if (clear) session_->command(protocol::CommandKind::Clear);
    if (quit) session_->command(protocol::CommandKind::Quit);
    if (stop) break;

    if (session_->frame_pending()) {
      if (auto out = session_->poll_frame(kFrameTurn)) on_outcome(*out);
    } else if (session_->live_nodes() == 0 || paused) {
      session_->pump(kTurn);  // hellos, heartbeats, the records of the last frames
    }
    if (!session_->frame_pending() && session_->live_nodes() > 0 && !paused) {
      std::optional<double> tune;
      {
        std::lock_guard lock(mutex_);
        tune = std::exchange(tune_pending_, std::nullopt);
      }
      if (tune) {  // between frames: the tuner asks its own
        run_tune(*tune);
        continue;
      }
      std::optional<protocol::State> state;
      std::optional<std::pair<std::vector<std::string>, PlotOverlay>> overlay;
      std::optional<std::optional<double>> budget;
      RenderParams wanted_params;
      bool capture = false;
      bool refine_at_rest = true;
      {
        std::lock_guard lock(mutex_);
        refine_at_rest = refine_at_rest_;
        budget = std::exchange(budget_pending_, std::nullopt);
        wanted_params = wanted_shared_.params;
        if (dirty_) {
          state = wanted_shared_;
          stats_shared_.last_coalesced = pending_events_;
          ++stats_shared_.state_broadcasts;
          pending_events_ = 0;
          dirty_ = false;
        }
        capture = std::exchange(capture_pending_, false);
        overlay = std::exchange(overlay_pending_, std::nullopt);
      }
      if (budget) {
        if (control_ && !*budget) {  // let go: the user's parameters again, at once
          protocol::State next = state ? *state : session_->state();
          next.params = wanted_params;
          state = next;
        }
        control_.reset();
        if (*budget) {
          SessionScript script;
          script.budget_ms = **budget;
          script.reference_params = session_->state().reference_params;
          auto c = RunControl::create(script, wall_, **budget, "voltune");
          if (c) control_ = std::move(c).value();
          else on_log("head", c.error().message);
        }
      }
      std::optional<protocol::RefinePass> refine;
      bool refined = false;
      if (control_) {
        // Every frame: the controller's setting on the user's parameters, or
        // at rest a refinement pass (RunControl::plan).
        control_->set_refine(refine_at_rest);
        protocol::State next = state ? *state : session_->state();
        const auto plan =
            control_->plan(wanted_params, next.camera, next.transfer_function, next.reference_params, *session_);
        next.params = plan.params;
        refine = plan.refine;
        refined = plan.refined;
        state = next;
      }
      if (refined && !capture && !overlay) {
        // Every pass of this rest is on the wall: nothing to ask until a change.
        {
          std::lock_guard lock(mutex_);
          stats_shared_.refined = true;
        }
        session_->pump(kTurn);
        refresh_nodes();
        continue;
      }
      if (state) {
        if (auto s = session_->set_state(*state); !s) {
          // The daemons would refuse it (e.g. a transfer function too large
          // for the wire): say so once per change and keep the last state.
          on_log("head", "state not sent: " + s.error().message);
          session_->pump(kTurn);
          refresh_nodes();
          continue;
        }
      }
      if (control_) control_->frame_asked(session_->next_frame_id(), session_->live_nodes());
      if (overlay) {
        if (auto s = session_->set_overlay(overlay->first, overlay->second); !s) on_log("head", s.error().message);
      }
      if (capture) session_->command(protocol::CommandKind::CaptureReference);
      const std::uint64_t id = session_->request_frame(protocol::ImageRequest::Preview, width, refine);
      std::lock_guard lock(mutex_);
      if (capture) reference_frame_shared_ = id;
      stats_shared_.refine_pass = refine;
      stats_shared_.refined = false;
      stats_shared_.held_budget_ms.reset();
      if (control_) {
        stats_shared_.held_budget_ms = held_budget_;
        stats_shared_.held_sample_dist = session_->state().params.sample_dist;
        stats_shared_.held_image_factor = session_->state().params.image_factor;
      }
      requested_.push_back(id);
      ++stats_shared_.frames_requested;
    }
    refresh_nodes();
    const double cpu_now = thread_cpu_ms();
    std::lock_guard lock(mutex_);
    thread_cpu_ms_ += cpu_now - cpu_before;
    cpu_before = cpu_now;
  }
}

// ---- GUI thread -------------------------------------------------------------

std::vector<std::uint64_t> WallLink::update(std::uint32_t preview_width) {
  const auto t0 = Clock::now();
  std::vector<MetricRecord> records;
  std::vector<std::uint64_t> requested;
  {
    std::lock_guard lock(mutex_);
    preview_width_ = preview_width;
    records.swap(inbox_);
    requested.swap(requested_);
    nodes_ = nodes_shared_;
    const std::uint64_t input_events = stats_.input_events;
    stats_ = stats_shared_;
    stats_.input_events = input_events;
    reference_frame_ = reference_frame_shared_;
    tune_ = tune_shared_;
    while (!events_shared_.empty()) {
      events_.push_back(std::move(events_shared_.front()));
      events_shared_.pop_front();
    }
    for (std::size_t i = 0; i < wall_.nodes.size(); ++i) preview_.node_frames[i] = canvas_.node_frame(i);
    preview_.tiles_added = canvas_.tiles_added();
    preview_.changed = canvas_changed_;
    timings_.wall_thread_cpu_ms = std::exchange(thread_cpu_ms_, 0.0);
    timings_.wall_thread_tiles_ms = std::exchange(tiles_ms_, 0.0);
  }
  while (events_.size() > kMaxEvents) events_.pop_front();
  const auto t1 = Clock::now();
  // The plot takes a wall frame's records together: every held record up to
  // the newest frame that all live nodes have reported (or all of them 1 s
  // after the first arrived), so one redraw per wall frame, not one per node
  // -- and a wall faster than the nodes' records never starves the plot.
  if (held_.empty() && !records.empty()) held_since_ = t1;
  for (auto& r : records) held_.push_back(std::move(r));
  std::optional<std::uint64_t> upto;
  if (!held_.empty()) {
    if (t1 - held_since_ > std::chrono::milliseconds(1000)) {
      upto = ~std::uint64_t{0};
    } else {
      std::uint64_t complete = ~std::uint64_t{0};
      bool every_node = true;
      for (std::size_t i = 0; i < nodes_.size() && every_node; ++i) {
        if (!nodes_[i].live) continue;
        std::optional<std::uint64_t> latest;
        for (const auto& r : held_) {
          if (r.node == wall_.nodes[i].id) latest = std::max(latest.value_or(0), r.frame_id);
        }
        every_node = latest.has_value();
        if (latest) complete = std::min(complete, *latest);
      }
      if (every_node) upto = complete;
    }
  }
  std::size_t handed = 0;
  if (upto) {
    std::vector<MetricRecord> later;
    for (auto& r : held_) {
      if (r.frame_id > *upto) {
        later.push_back(std::move(r));
        continue;
      }
      model_.add(r);
      landing_.plotted(r, stats_.last_frame_id);
      store(r);
      plot_frame_ = std::max(plot_frame_, r.frame_id);
      ++handed;
    }
    held_.assign(std::make_move_iterator(later.begin()), std::make_move_iterator(later.end()));
    if (!held_.empty()) held_since_ = t1;
  }
  timings_.records = handed;
  timings_.records_ms = ms_since(t1);
  timings_.update_ms = ms_since(t0);
  return requested;
}

void WallLink::store(const MetricRecord& r) {
  for (std::size_t i = 0; i < wall_.nodes.size(); ++i) {
    if (wall_.nodes[i].id != r.node) continue;
    auto& store = records_[i];
    // Keep what the plot can show (a few more for lines arriving out of order).
    const std::size_t keep = model_.history_frames() + 4;
    auto at = std::find_if(store.begin(), store.end(), [&](const MetricRecord& m) { return m.frame_id >= r.frame_id; });
    if (at != store.end() && at->frame_id == r.frame_id) {
      *at = r;
    } else {
      store.insert(at, r);
    }
    while (store.size() > keep) store.pop_front();
  }
}

bool WallLink::take_preview(ImageRGBA8& out) {
  std::lock_guard lock(mutex_);
  if (!canvas_changed_ && out.width == canvas_.image().width && out.height == canvas_.image().height) return false;
  out = canvas_.image();
  canvas_changed_ = false;
  preview_.changed = false;
  return true;
}

bool WallLink::change_pending() const {
  std::lock_guard lock(mutex_);
  return dirty_;
}

void WallLink::set_camera(const Camera& camera, unsigned events) {
  wanted_.camera = camera;
  stats_.input_events += events;
  std::lock_guard lock(mutex_);
  wanted_shared_.camera = camera;
  dirty_ = true;
  pending_events_ += events;
}

void WallLink::set_params(const RenderParams& params) {
  wanted_.params = params;
  wanted_.reference_params = reference_params(params);
  ++stats_.input_events;
  std::lock_guard lock(mutex_);
  wanted_shared_.params = wanted_.params;
  wanted_shared_.reference_params = wanted_.reference_params;
  dirty_ = true;
  ++pending_events_;
}

void WallLink::set_transfer_function(const TransferFunction& tf) {
  wanted_.transfer_function = tf;
  ++stats_.input_events;
  std::lock_guard lock(mutex_);
  wanted_shared_.transfer_function = tf;
  dirty_ = true;
  ++pending_events_;
}

void WallLink::start_tune(double budget_ms) {
  std::lock_guard lock(mutex_);
  tune_pending_ = budget_ms;
  tune_cancel_ = false;
  tune_shared_.running = true;  // shown at once; the wall thread starts it between frames
  tune_shared_.progress = "waiting for the wall";
}

void WallLink::cancel_tune() {
  std::lock_guard lock(mutex_);
  tune_cancel_ = true;
  if (tune_pending_) {  // not started yet
    tune_pending_.reset();
    tune_shared_.running = false;
  }
}

void WallLink::run_tune(double budget_ms) {
  // The controller would fight the tuner over the parameters: it pauses,
  // and holds its budget again afterwards (from the setting the GUI then
  // makes the user's), so "hold budget" stays what the panel says.
  const bool was_holding = control_ != nullptr;
  control_.reset();
  protocol::State base;
  std::uint64_t finished = 0;
  {
    std::lock_guard lock(mutex_);
    base = wanted_shared_;
    finished = tune_shared_.finished;
    tune_shared_ = TuneStatus{};
    tune_shared_.running = true;
    tune_shared_.finished = finished;
    tune_shared_.progress = "starting";
  }
  if (was_holding) on_log("head", "tune to budget: the held budget pauses while the tuner measures");
  sweep::WallScene scene{base.volume, base.transfer_function, base.reference_params, {"current view"}, {base.camera}};
  sweep::WallMeasurer measurer(*session_, scene);
  measurer_ = &measurer;
  tune::Options options;
  options.budget_ms = budget_ms;
  options.views = 1;
  const tune::ProgressFn progress = [this](const tune::Progress& p) {
    std::lock_guard lock(mutex_);
    tune_shared_.progress = p.phase + (p.detail.empty() ? "" : ": " + p.detail);
    tune_shared_.evaluations = p.evaluations;
    tune_shared_.estimated_evaluations = p.estimated_evaluations;
    tune_shared_.frames = p.frames;
    return !tune_cancel_ && !stop_;
  };
  Result<tune::TuneResult> result = make_error("the tuner did not run");
  try {
    result = tune::tune_on_wall(measurer, base.params, tune::default_space(base.params), options, progress);
  } catch (const std::exception& e) {  // a wall error must not end the GUI
    result = make_error(std::string("tune: ") + e.what());
  }
  measurer_ = nullptr;
  std::lock_guard lock(mutex_);
  TuneStatus& t = tune_shared_;
  t.running = false;
  t.finished = finished + 1;
  if (!result) {
    t.error = result.error().message;
  } else {
    t.found = result->found;
    t.feasible = result->feasible;
    t.verified = result->verified;
    t.cancelled = result->cancelled;
    t.choice = result->choice;
    t.worst_time_ms = result->worst_time_ms;
    t.worst_mssim = result->per_view.empty() ? 0.0 : result->per_view.front().mssim;
    t.reference_ms = result->reference_ms.empty() ? 0.0 : result->reference_ms.front();
    t.frames = result->frames;
    t.evaluations = result->evaluations;
    t.note = result->note;
  }
  // The wall shows the tuner's last setting: the user's state again with the
  // next frame (the GUI then sets the choice as the user's parameters).
  dirty_ = true;
  if (was_holding && !budget_pending_) budget_pending_ = held_budget_;
}

void WallLink::set_refine_at_rest(bool on) {
  std::lock_guard lock(mutex_);
  refine_at_rest_ = on;
}

Status WallLink::set_budget(std::optional<double> budget_ms) {
  if (budget_ms) {
    if (auto s = check_budget_ms(*budget_ms, "hold budget"); !s) return s;
  }
  std::lock_guard lock(mutex_);
  budget_pending_ = budget_ms;
  held_budget_ = budget_ms;
  return ok_status();
}

void WallLink::set_overlay(std::vector<std::string> nodes, PlotOverlay overlay) {
  std::lock_guard lock(mutex_);
  overlay_pending_.emplace(std::move(nodes), std::move(overlay));
}

void WallLink::capture_reference() {
  std::lock_guard lock(mutex_);
  capture_pending_ = true;
}

void WallLink::clear_measurements() {
  std::lock_guard lock(mutex_);
  clear_pending_ = true;
  reference_frame_shared_.reset();
}

void WallLink::set_paused(bool paused) {
  std::lock_guard lock(mutex_);
  paused_ = paused;
}

void WallLink::quit_nodes() {
  std::lock_guard lock(mutex_);
  quit_pending_ = true;
}

const MetricRecord* WallLink::record(const std::string& node, std::uint64_t frame_id) const {
  for (std::size_t i = 0; i < wall_.nodes.size(); ++i) {
    if (wall_.nodes[i].id != node) continue;
    for (const auto& r : records_[i]) {
      if (r.frame_id == frame_id) return &r;
    }
  }
  return nullptr;
}

std::vector<MetricRecord> WallLink::records_of_frame(std::uint64_t frame_id) const {
  std::vector<MetricRecord> out;
  for (const auto& store : records_) {
    for (const auto& r : store) {
      if (r.frame_id == frame_id) out.push_back(r);
    }
  }
  return out;
}

std::size_t WallLink::nodes_reference_pending() const {
  std::size_t n = 0;
  for (const auto& store : records_) {
    if (!store.empty() && store.back().reference_pending) ++n;
  }
  return n;
}

std::size_t WallLink::nodes_with_reference() const {
  if (!reference_frame_) return 0;
  std::size_t n = 0;
  for (const auto& store : records_) {
    if (!store.empty() && store.back().frame_id >= *reference_frame_ && store.back().psnr) ++n;
  }
  return n;
}

}  // namespace voltune::gui
