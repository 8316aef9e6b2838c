#include "display/daemon.hpp"

#include <poll.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <random>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <thread>

#include "common/image_quality.hpp"
#include "common/net/curve.hpp"
#include "common/volume_access.hpp"
#include "common/volume_io.hpp"
#include "display/frame_record.hpp"
#include "common/gpu/presenter.hpp"
#include "common/overlay_raster.hpp"

namespace voltune {

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

using Clock = std::chrono::steady_clock;

void log_line(const std::string& node, const std::string& text) {
  std::fprintf(stderr, "[voltune-display %s] %s\n", node.c_str(), text.c_str());
  std::fflush(stderr);
}

}  // namespace

DisplayDaemon::DisplayDaemon(const DaemonOptions& options, GpuContext& gpu, Presenter* presenter)
    : options_(options),
      gpu_(gpu),
      presenter_(presenter),
      caster_(std::make_unique<RayCaster>(gpu.device)),
      references_(options.reference_cache),
      node_id_(options.wall.nodes.at(options.node).id),
      token_(protocol::is_token(options.token) ? options.token : protocol::new_token()),
      view_(tile_view(options.wall, options.node)),
      context_(1),
      events_(context_, zmq::socket_type::sub),
      records_(context_, zmq::socket_type::dealer),
      trace_(std::getenv("VOLTUNE_TRACE") != nullptr),
      watch_(std::chrono::milliseconds(options.wall.timeouts.heartbeat_ms), Clock::now()) {
  events_.set(zmq::sockopt::linger, 0);
  events_.set(zmq::sockopt::subscribe, std::string(protocol::kTopicAll));
  events_.set(zmq::sockopt::subscribe, node_id_);
  if (const auto& head_keys = options.wall.head.curve) {
    const CurveKeys& own = *options.wall.nodes.at(options.node).curve;
    if (auto s = net::make_curve_client(events_, own, head_keys->public_key); !s) {
      throw std::runtime_error(s.error().message);
    }
  }
  events_monitor_ = std::make_unique<ConnectionMonitor>(context_, events_, "events." + std::to_string(getpid()));
  events_.connect(node_event_connect_endpoint(options.wall, options.node));
  open_records_socket();
  if (options.exit_with > 0) pidfd_ = static_cast<int>(syscall(SYS_pidfd_open, options.exit_with, 0));
}

DisplayDaemon::~DisplayDaemon() {
  gpu_.device.wait_idle();
  if (pidfd_ >= 0) close(pidfd_);
}

void DisplayDaemon::open_records_socket() {
  // Records must not be lost: queue while the head is away, and let a few
  // seconds of them drain at exit (run() shortens that when no head is there).
  records_.set(zmq::sockopt::sndhwm, 100000);
  records_.set(zmq::sockopt::linger, 5000);
  records_.set(zmq::sockopt::maxmsgsize, static_cast<std::int64_t>(protocol::kMaxTileImageBytes));
  // A routing id of our own (random, never starting with 0, which ZeroMQ
  // reserves): the head ties this node's name to this connection.
  {
    std::random_device rd;
    std::string id(16, '\0');
    for (auto& ch : id) ch = static_cast<char>(1 + rd() % 255);
    records_.set(zmq::sockopt::routing_id, zmq::buffer(id));
  }
  if (const auto& head_keys = options_.wall.head.curve) {
    const CurveKeys& own = *options_.wall.nodes.at(options_.node).curve;
    if (auto s = net::make_curve_client(records_, own, head_keys->public_key); !s) {
      throw std::runtime_error(s.error().message);
    }
  }
  records_monitor_ = std::make_unique<ConnectionMonitor>(
      context_, records_, "records." + std::to_string(getpid()) + "." + std::to_string(records_generation_++));
  std::string endpoint = node_record_connect_endpoint(options_.wall, options_.node);
  // Tests force the first connection to connect to itself (the source-port
  // syntax of ZeroMQ), as the kernel may do on its own.
  if (const char* port = std::getenv("VOLTUNE_TEST_RECORDS_SOURCE_PORT"); port != nullptr && records_generation_ == 1) {
    endpoint = "tcp://" + options_.wall.nodes.at(options_.node).bind + ":" + port + ";" +
               endpoint.substr(endpoint.find(';') + 1);
    log_line(node_id_, "test: records socket connects from port " + std::string(port));
  }
  records_.connect(endpoint);
  acked_session_.clear();
}

void DisplayDaemon::reconnect_records(const std::string& why) {
  const auto now = Clock::now();
  watch_.reconnected(now);
  log_line(node_id_, "records: " + why + "; reconnecting on a new connection (next check in " +
                         std::to_string(watch_.patience().count()) + " ms)");
  records_monitor_.reset();
  records_.set(zmq::sockopt::linger, 0);  // what is queued there never reached the head
  records_.close();
  records_ = zmq::socket_t(context_, zmq::socket_type::dealer);
  open_records_socket();
  send_hello();  // the new connection must claim the name
  last_liveness_ = now;
}

void DisplayDaemon::send(protocol::AnyMessage body) {
  const std::string bytes = protocol::encode({++send_seq_, std::move(body)});
  if (trace_) log_line(node_id_, "send: " + bytes.substr(0, 120));
  records_.send(zmq::buffer(bytes), zmq::send_flags::none);
}

void DisplayDaemon::log_limited(const std::string& kind, const std::string& text) {
  if (auto line = log_limits_.admit(kind, text)) log_line(node_id_, *line);
}

void DisplayDaemon::send_hello() {
  std::vector<std::string> caps = {"counters"};
  const auto& info = gpu_.device.info();
  if (info.timestamp_valid_bits > 0) caps.push_back("timestamps");
  if (info.calibrated_monotonic) caps.push_back("calibrated_timestamps");
  if (presenter_ != nullptr) caps.push_back("window");
  send(protocol::Hello{node_id_, static_cast<std::int64_t>(getpid()), info.name, protocol::kProtocolVersion, caps,
                       token_});
}

void DisplayDaemon::send_heartbeat() {
  protocol::Heartbeat h{node_id_,      head_session_, state_ ? state_->state_seq : 0, last_frame_id_,
                        rendering_,    heard_seq_,    loading_};
  if (h.loading) {
    h.loading->elapsed_ms = std::chrono::duration<double, std::milli>(Clock::now() - loading_since_).count();
  }
  send(std::move(h));
}

void DisplayDaemon::send_liveness() {
  // Hello until the head that speaks now has welcomed us and acknowledged
  // this connection as the one holding our name; heartbeats after that.
  const bool hello = head_session_.empty() || acked_session_ != head_session_ ||
                     (!heard_session_.empty() && heard_session_ != head_session_);
  if (hello) send_hello();
  else send_heartbeat();
  last_liveness_ = Clock::now();
}

void DisplayDaemon::send_error(const std::string& message) {
  log_line(node_id_, "error: " + message);
  send(protocol::ErrorReport{node_id_, message.substr(0, 4000)});
}

void DisplayDaemon::read_replies() {
  while (true) {
    zmq::message_t msg;
    if (!records_.recv(msg, zmq::recv_flags::dontwait)) break;
    auto parsed = protocol::parse_message(msg.to_string_view(), "records socket (from the head)", protocol::Channel::Any);
    if (!parsed) {
      status_.count(parsed.error());
      log_limited("reply rejected", "rejected on the records socket: " + parsed.error().message);
      continue;
    }
    if (protocol::sent_by_display(parsed->body)) {
      // A display's message came back: this socket is connected to itself.
      reconnect_records("our own '" + std::string(protocol::type_of(parsed->body)) +
                        "' came back: the records socket is connected to itself (nothing listened on " +
                        node_record_connect_endpoint(options_.wall, options_.node) +
                        " when it connected, and the kernel gave it that port as its own)");
      return;
    }
    if (const auto* ack = std::get_if<protocol::Ack>(&parsed->body); ack != nullptr && ack->node == node_id_) {
      if (ack->holder) {
        acked_session_ = ack->head_session;
        watch_.answered(Clock::now());
      } else {
        acked_session_.clear();  // the head wants a hello on this connection
      }
    }
  }
}

void DisplayDaemon::check_join(Clock::time_point now) {
  if (auto self = records_monitor_->drain()) {
    reconnect_records("the records socket is connected to itself (" + *self + "): the head's port " +
                      std::to_string(options_.wall.head.record_port) +
                      " lies in the kernel's local port range (docs/wall.md, ports)");
    return;
  }
  (void)events_monitor_->drain();
  const std::string verdict = watch_.verdict(now, !head_session_.empty());
  if (!verdict.empty()) reconnect_records(verdict);
}

bool DisplayDaemon::parent_gone() {
  if (options_.exit_with <= 0) return false;
  if (pidfd_ >= 0) {
    pollfd p{pidfd_, POLLIN, 0};
    return ::poll(&p, 1, 0) > 0;
  }
  return ::kill(options_.exit_with, 0) != 0 && errno == ESRCH;
}

template <class T>
T DisplayDaemon::wait_busy(std::future<T>& work, const std::string& what) {
  const auto heartbeat = std::chrono::milliseconds(options_.wall.timeouts.heartbeat_ms);
  const auto tick = std::min(heartbeat, std::chrono::milliseconds(100));
  while (work.wait_for(tick) != std::future_status::ready) {
    if (g_stop != 0 || parent_gone()) {
      log_line(node_id_, std::string(g_stop != 0 ? "stopped by signal" : "the process it serves ended") +
                             " while " + what + "; exiting without waiting for it");
      std::_Exit(0);
    }
    if (Clock::now() - last_liveness_ >= heartbeat) send_liveness();
  }
  return work.get();
}

int DisplayDaemon::run() {
  const int rc = serve();
  // Records still queued go out if a head is listening; with none heard of
  // lately they could only wait for the linger to run out.
  const bool head_near = Clock::now() - last_head_event_ < 4 * std::chrono::milliseconds(options_.wall.timeouts.heartbeat_ms);
  records_.set(zmq::sockopt::linger, head_near ? 2000 : 0);
  return rc;
}

int DisplayDaemon::serve() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto heartbeat = std::chrono::milliseconds(options_.wall.timeouts.heartbeat_ms);
  last_liveness_ = Clock::now() - heartbeat;
  log_line(node_id_, "tile " + std::to_string(view_.tile.x) + "," + std::to_string(view_.tile.y) + "," +
                         std::to_string(view_.tile.width) + "," + std::to_string(view_.tile.height) + " of " +
                         std::to_string(view_.wall_width) + "x" + std::to_string(view_.wall_height) + " on " +
                         gpu_.device.info().name);
  while (!quit_ && g_stop == 0) {
    if (parent_gone()) {
      log_line(node_id_, "the process it serves (pid " + std::to_string(options_.exit_with) + ") ended; exiting");
      break;
    }
    const auto now = Clock::now();
    check_join(now);
    // Liveness only while the head's events socket is there: hellos queued
    // for a head that is away would reach it as a flood when it comes.
    if (now - last_liveness_ >= heartbeat && events_monitor_->connected()) send_liveness();
    zmq::pollitem_t items[] = {{static_cast<void*>(events_), 0, ZMQ_POLLIN, 0},
                               {static_cast<void*>(records_), 0, ZMQ_POLLIN, 0},
                               {static_cast<void*>(records_monitor_->events()), 0, ZMQ_POLLIN, 0},
                               {static_cast<void*>(events_monitor_->events()), 0, ZMQ_POLLIN, 0}};
    try {
      // With a background reference to render, the loop only looks for
      // what came in: a band goes where nothing waits (below).
      const long wait_ms = background_ ? 0 : std::max<long>(1, std::min<long>(100, heartbeat.count() / 4));
      zmq::poll(items, 4, std::chrono::milliseconds(wait_ms));
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;  // SIGTERM or SIGINT: the loop condition ends it
      throw;
    }
    if ((items[1].revents & ZMQ_POLLIN) != 0) read_replies();
    if ((items[0].revents & ZMQ_POLLIN) != 0) {
      std::vector<zmq::message_t> parts;
      const auto received = zmq::recv_multipart(events_, std::back_inserter(parts), zmq::recv_flags::dontwait);
      if (!received) continue;
      if (parts.size() != 2) {
        status_.malformed++;
        status_.last_error = "events message with " + std::to_string(parts.size()) + " frames, expected 2";
        log_limited("events frames", status_.last_error);
        continue;
      }
      if (!handle_event(parts[0].to_string(), parts[1].to_string())) return 1;
      if (pending_frame_ && state_ && state_->state_seq >= pending_frame_->state_seq) {
        const protocol::Frame frame = *pending_frame_;
        pending_frame_.reset();
        render_frame(frame);
      }
    }
    // Between frames only (a frame renders inside handle_event): one band
    // after every frame answered, so the reference lands even on the node
    // the wall waits for (whose next request is always already there), and
    // more while no message waits.
    const bool idle = (items[0].revents & ZMQ_POLLIN) == 0 && (items[1].revents & ZMQ_POLLIN) == 0;
    if (background_ && !pending_frame_ && (band_owed_ || idle)) {
      band_owed_ = false;
      render_background_band();
    }
  }
  log_line(node_id_, quit_ ? "quit" : g_stop != 0 ? "stopped by signal" : "exiting");
  return 0;
}

bool DisplayDaemon::handle_event(const std::string& topic, const std::string& bytes) {
  if (trace_) log_line(node_id_, "event on '" + topic + "': " + bytes.substr(0, 120));
  if (!protocol::topic_addresses(topic, node_id_)) return true;  // a longer id sharing our prefix
  auto parsed = protocol::parse_message(bytes, "events socket (topic '" + topic + "')", protocol::Channel::Events);
  if (!parsed) {
    const protocol::ProtocolError& e = parsed.error();
    status_.count(e);
    log_limited("rejected " + std::string(protocol::to_string(e.kind)), "rejected: " + e.message);
    if (e.kind == protocol::ProtocolErrorKind::VersionMismatch) {
      send_error(protocol::version_mismatch_text(e.peer_version, "the head", "this daemon"));
      return false;  // a head of another version: nothing we can do
    }
    return true;
  }
  last_head_event_ = Clock::now();
  return std::visit(
      [&](const auto& m) -> bool {
        using T = std::decay_t<decltype(m)>;
        if constexpr (requires { m.head_session; }) watch_.heard_head(last_head_event_, m.head_session);
        else watch_.heard_head(last_head_event_);
        if constexpr (requires { m.head_session; }) {
          if constexpr (!std::is_same_v<T, protocol::Welcome>) heard_session_ = m.head_session;
          if (topic == protocol::kTopicAll && m.head_session == head_session_) heard_seq_ = parsed->seq;
        }
        if constexpr (std::is_same_v<T, protocol::Welcome>) {
          if (m.node == node_id_) {
            heard_session_ = m.head_session;
            watch_.answered(Clock::now());  // the head heard our hello
            if (m.head_session != head_session_) join_session(m.head_session);
          }
        } else if constexpr (std::is_same_v<T, protocol::State>) {
          if (!of_my_session(m.head_session, T::kType)) return true;
          if (!state_ || m.state_seq > state_->state_seq) apply_state(m);
        } else if constexpr (std::is_same_v<T, protocol::Frame>) {
          if (!of_my_session(m.head_session, T::kType)) return true;
          if (m.frame_id == answered_frame_ && m.frame_id != 0) {
            resend_answers(m);  // asked again: our answer was lost
            return true;
          }
          if (m.frame_id <= last_frame_id_) return true;  // an older request re-sent
          if (state_ && state_->state_seq >= m.state_seq) {
            render_frame(m);
          } else {
            pending_frame_ = m;  // its state is on its way
          }
        } else if constexpr (std::is_same_v<T, protocol::Command>) {
          if (!of_my_session(m.head_session, T::kType)) return true;
          switch (m.command) {
            case protocol::CommandKind::Quit: quit_ = true; break;
            case protocol::CommandKind::Clear:
              references_ = ReferenceCache(options_.reference_cache);
              followed_.reset();  // cleared: no reference follows a TF edit until the next capture
              background_.reset();
              break;
            case protocol::CommandKind::CaptureReference: capture_reference(); break;
          }
        } else if constexpr (std::is_same_v<T, protocol::Overlay>) {
          if (!of_my_session(m.head_session, T::kType)) return true;
          // Only on this node's own topic: "all" would put one plot on every tile.
          if (topic != node_id_) return true;
          if (!overlay_ || m.revision > overlay_->revision) overlay_ = m;
        } else if constexpr (std::is_same_v<T, protocol::ErrorReport>) {
          // Logged, not obeyed: a version mismatch shows up in our own parser
          // (the head's events carry its version), and anyone can send bytes.
          log_limited("head error", "the head reports: " + m.message);
        }
        return true;
      },
      parsed->body);
}

bool DisplayDaemon::of_my_session(const std::string& head_session, std::string_view type) {
  if (!head_session_.empty() && head_session == head_session_) return true;
  // Before a welcome, or from another head (an earlier one's last events, or
  // a program holding the head's ports): nothing of it may stick.
  if (foreign_sessions_.size() < 64 && foreign_sessions_.insert(head_session).second) {
    log_line(node_id_, "ignoring '" + std::string(type) + "' of head session '" + head_session.substr(0, 64) +
                           "' (" + (head_session_.empty() ? "not welcomed yet" : "joined '" + head_session_ + "'") +
                           ")");
  }
  return false;
}

void DisplayDaemon::join_session(const std::string& head_session) {
  log_line(node_id_, (head_session_.empty() ? "joined head session '" : "a new head session '") +
                         head_session.substr(0, 64) + "'" + (head_session_.empty() ? "" : "; starting clean"));
  head_session_ = head_session;
  // Nothing of the previous head survives: its state (a new head counts
  // state_seq from 1 again), its frame counter and a frame waiting for its
  // state. The loaded volume stays as a cache, checked again on the next state.
  state_.reset();
  overlay_.reset();
  pending_frame_.reset();
  followed_.reset();
  background_.reset();
  last_frame_id_ = 0;
  heard_seq_ = 0;
  answered_frame_ = 0;
  answers_.clear();
  foreign_sessions_.clear();
  // A heartbeat naming the session tells the head its events reach us.
  send_heartbeat();
  last_liveness_ = Clock::now();
}

namespace {

// A file volume's modification time and size, to notice it changed on disk
// between sessions; nothing for procedural specs.
std::optional<std::pair<std::int64_t, std::uintmax_t>> volume_stamp(const std::string& spec) {
  std::error_code ec;
  const std::filesystem::path path(spec);
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  const auto size = std::filesystem::file_size(path, ec);
  const auto time = std::filesystem::last_write_time(path, ec);
  if (ec) return std::nullopt;
  return std::pair{static_cast<std::int64_t>(time.time_since_epoch().count()), size};
}

}  // namespace

Status DisplayDaemon::load_volume_for(const std::string& spec) {
  // The wall's data folders first: a path outside is refused without
  // looking at it, so the reply does not tell whether it exists.
  if (auto allowed = check_volume_allowed(options_.wall, spec); !allowed) return allowed.error();
  // On a worker thread (only it touches the GPU until it is done), so the
  // loop keeps heartbeating: a load may take longer than node_lost_ms.
  loading_ = protocol::Loading{};
  loading_since_ = Clock::now();
  // Tests stand in for a slow disk (a load longer than node_lost_ms).
  const char* delay = std::getenv("VOLTUNE_TEST_LOAD_DELAY_MS");
  const long delay_ms = delay != nullptr ? std::strtol(delay, nullptr, 10) : 0;
  auto work = std::async(std::launch::async, [this, spec, delay_ms]() -> Status {
    if (delay_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    try {
      // A procedural spec never names a file, even if one of that name exists.
      // Every file the header names is checked against the data folders too.
      const VolumeFileScope scope(options_.wall.data_dirs, volume_byte_limit(options_.wall));
      auto volume = is_procedural_spec(spec) ? make_procedural_volume(spec) : load_volume(spec);
      if (!volume) return volume.error();
      if (auto s = caster_->set_volume(*volume); !s) return s.error();
    } catch (const std::exception& e) {  // the loaders return errors; this is the net under them
      return make_error("volume '" + spec + "': " + e.what());
    }
    return ok_status();
  });
  Status result = wait_busy(work, "loading " + spec);
  loading_.reset();
  return result;
}

void DisplayDaemon::apply_state(const protocol::State& state) {
  const bool fresh_session = !state_;
  if (state.volume != loaded_volume_ || (fresh_session && volume_stamp(state.volume) != loaded_stamp_)) {
    const auto start = Clock::now();
    const bool changed_on_disk = state.volume == loaded_volume_;
    loaded_volume_.clear();
    if (changed_on_disk) references_ = ReferenceCache(options_.reference_cache);  // of the old data
    if (auto s = load_volume_for(state.volume); !s) {
      volume_error_ = s.error().message;
      send_error(volume_error_);
    } else {
      volume_error_.clear();
      loaded_volume_ = state.volume;
      loaded_stamp_ = volume_stamp(state.volume);
      log_line(node_id_, "loaded " + state.volume + " in " +
                             std::to_string(std::chrono::duration<double>(Clock::now() - start).count()) + " s");
    }
  }
  if (!state_ || state.transfer_function.to_json() != state_->transfer_function.to_json()) {
    caster_->set_transfer_function(state.transfer_function);
  }
  state_ = state;
  plan_background_reference();
}

std::string DisplayDaemon::reference_key() const {
  return ReferenceCache::key_of(*caster_, state_->transfer_function, state_->camera, view_,
                                state_->reference_params);
}

void DisplayDaemon::capture_reference() {
  if (!state_ || !volume_error_.empty() || loaded_volume_.empty()) return;
  auto r = references_.get(*caster_, state_->transfer_function, state_->camera, view_, state_->reference_params,
                           [this](double) {
                             if (Clock::now() - last_liveness_ >= std::chrono::milliseconds(options_.wall.timeouts.heartbeat_ms)) {
                               send_liveness();
                             }
                           });
  if (!r) {
    send_error("reference: " + r.error().message);
    return;
  }
  followed_ = FollowedView{state_->camera, state_->reference_params};
  if (background_ && background_->key() == r->key) background_.reset();  // rendered at once instead
}

void DisplayDaemon::plan_background_reference() {
  // Only the followed view: a moving camera would start references that are
  // stale before they land (docs/metrics.md, "Quality after a TF edit").
  const bool shows_followed = followed_ && state_ && volume_error_.empty() && !loaded_volume_.empty() &&
                              followed_->camera.to_json() == state_->camera.to_json() &&
                              followed_->reference_params == state_->reference_params;
  if (!shows_followed) {
    background_.reset();  // of a TF, volume or view no longer shown: the caster no longer holds its scene
    return;
  }
  const std::string key = reference_key();
  if (background_ && background_->key() == key) return;
  background_.reset();  // one at a time: of an older TF, superseded
  if (references_.find(key, view_)) return;
  background_.emplace(key, tf_fingerprint_hex(state_->transfer_function), state_->camera, view_,
                      state_->reference_params);
  log_line(node_id_, "rendering the reference of transfer function '" + state_->transfer_function.name + "' (" +
                         tf_fingerprint_hex(state_->transfer_function) + ") in the background, between frames");
}

void DisplayDaemon::render_background_band() {
  // A band takes about as long as the last frame, or a twentieth of the
  // whole reference when that is longer (so it lands within about 20 frames
  // even on the node the wall waits for); 5 to 250 ms. It delays a frame
  // asked meanwhile by that much at most.
  constexpr double kLandingFrames = 20.0;
  const double target_ms =
      std::clamp(std::max(last_frame_ms_, background_->estimated_total_ms() / kLandingFrames), 5.0, 250.0);
  Status s = ok_status();
  try {
    s = background_->render_band(*caster_, target_ms);
  } catch (const std::exception& e) {  // a device error: no reference, the head hears why
    s = make_error(e.what());
  }
  if (!s) {
    send_error("background reference: " + s.error().message);
    background_.reset();
    return;
  }
  if (!background_->done()) return;
  const std::uint32_t bands = background_->bands();
  Reference r = std::move(*background_).finish();
  background_.reset();
  log_line(node_id_, "background reference " + r.key + " landed: " + std::to_string(bands) + " bands, " +
                         std::to_string(static_cast<long>(std::lround(r.render_ms))) + " ms of rendering");
  references_.put(r);
}

void DisplayDaemon::fail_frame(const protocol::Frame& frame, const std::string& why) {
  log_line(node_id_, "cannot render frame " + std::to_string(frame.frame_id) + ": " + why);
  last_frame_id_ = frame.frame_id;  // answered: a re-sent request gets the same answer again
  answered_frame_ = frame.frame_id;
  answers_ = {protocol::FrameFailed{node_id_, head_session_, frame.frame_id, frame.state_seq, why.substr(0, 4000)}};
  send(answers_.front());
}

void DisplayDaemon::resend_answers(const protocol::Frame& frame) {
  log_limited("resend", "frame " + std::to_string(frame.frame_id) + " asked again: sending its " +
                            std::to_string(answers_.size()) + " answer(s) again");
  for (const auto& m : answers_) send(m);
}

void DisplayDaemon::render_frame(const protocol::Frame& frame) {
  if (!volume_error_.empty() || loaded_volume_.empty()) {
    fail_frame(frame, volume_error_.empty() ? "no volume loaded" : volume_error_);
    return;
  }
  if (state_->state_seq != frame.state_seq) {
    // The head changes its state only between frames; a frame of an older
    // state would be rendered with the wrong scene.
    fail_frame(frame, "asked with state " + std::to_string(frame.state_seq) + ", but state " +
                          std::to_string(state_->state_seq) + " came before it");
    return;
  }
  RenderOptions options;
  options.blend = options_.wall.nodes[options_.node].blend;
  // A refinement pass renders the reference params on one pixel lattice into
  // the tile shown last (common/refinement.hpp); every other frame seeds it.
  const std::optional<protocol::RefinePass> refine = frame.refine;
  const RenderParams& params = refine ? state_->reference_params : state_->params;
  options.seed_refinement = !refine;
  if (refine) options.interleave = RenderOptions::Interleave{refine->stride, refine_offset(refine->stride, refine->pass)};
  // Render on a worker thread and keep heartbeating meanwhile: a frame that
  // takes longer than the head's node_lost_ms must not look like a dead node.
  // Only the worker touches the GPU until it is done; the sockets stay here.
  rendering_ = frame.frame_id;
  auto pending = std::async(std::launch::async, [&]() -> Result<FrameResult> {
    if (refine && !caster_->has_refinement_seed(state_->camera, view_)) {
      // Nothing of this view to refine (this daemon joined, or the volume
      // reloaded, since the last frame): the state's frame first, as the seed.
      RenderOptions seed = options;
      seed.interleave.reset();
      seed.seed_refinement = true;
      if (auto r = caster_->render(state_->camera, view_, state_->params, seed); !r) return r.error();
    }
    return caster_->render(state_->camera, view_, params, options);
  });
  Result<FrameResult> result = make_error("no result");
  try {
    result = wait_busy(pending, "rendering frame " + std::to_string(frame.frame_id));
  } catch (const std::exception& e) {  // a device error: this frame fails, the head hears why
    rendering_ = 0;
    fail_frame(frame, std::string("render: ") + e.what());
    return;
  }
  rendering_ = 0;
  if (!result) {
    fail_frame(frame, result.error().message);
    return;
  }
  last_frame_ms_ = result->timings.frame_ms;
  // The plot goes over what is shown (after edge blending) and over the tile
  // sent back, never into the image the quality metrics compare.
  const auto overlay_start = Clock::now();
  const bool overlay_shown = overlay_ && overlay_->overlay.visible;
  if (overlay_shown) {
    caster_->edit_shown_image([&](std::uint8_t* rgba, std::uint32_t w, std::uint32_t h) {
      composite_overlay(overlay_->overlay, view_.tile.x, view_.tile.y, rgba, w, h);
    });
  }
  const double overlay_ms = std::chrono::duration<double, std::milli>(Clock::now() - overlay_start).count();
  const auto present_start = Clock::now();
  if (presenter_ != nullptr) {
    presenter_->present(caster_->output_buffer(), caster_->shown_image_offset(), view_.tile.width,
                        view_.tile.height);
  }
  const double present_ms = std::chrono::duration<double, std::milli>(Clock::now() - present_start).count();
  last_frame_id_ = frame.frame_id;
  answered_frame_ = frame.frame_id;
  answers_ = {protocol::FrameDone{node_id_, head_session_, frame.frame_id, state_->state_seq,
                                  result->timings.frame_ms + present_ms + overlay_ms}};
  send(answers_.front());
  band_owed_ = true;

  // After frame_done: the lock need not wait for quality metrics or images.
  const RecordContext context{node_id_, frame.frame_id, state_->volume, state_->transfer_function.name,
                              state_->camera, view_, params};
  MetricRecord record = make_record(*result, gpu_.device.info(), context);
  if (refine) {
    record.refine_pass = refine->pass;
    record.refine_passes = std::uint64_t{refine->stride} * refine->stride;
  }
  record.breakdown.present_ms = present_ms + overlay_ms;  // drawing the plot counts as presenting
  record.frame_ms += present_ms + overlay_ms;
  record.tf_fingerprint = tf_fingerprint_hex(state_->transfer_function);
  const std::string key = reference_key();
  if (auto ref = references_.find(key, view_)) {
    // The key covers the TF; the check makes "never against another TF's
    // reference" hold even for a key collision or a mislabelled disk entry.
    if (ref->tf == record.tf_fingerprint) {
      const auto q_start = Clock::now();
      if (auto q = compare_images(result->image, ref->image)) {
        set_quality(record, *q);
        record.reference = "cache:" + key;
        record.reference_ms = ref->render_ms;
        record.reference_tf = ref->tf;
      }
      record.breakdown.quality_ms = std::chrono::duration<double, std::milli>(Clock::now() - q_start).count();
    } else {
      log_limited("reference tf", "reference " + key + " was rendered with TF " + ref->tf + ", the frame's is " +
                                      record.tf_fingerprint + ": no quality against it");
    }
  } else {
    record.reference_pending = background_ && background_->key() == key;
  }
  answers_.push_back(protocol::Record{node_id_, head_session_, frame.frame_id, record});
  send(answers_.back());

  if (frame.want_image != protocol::ImageRequest::None) {
    if (overlay_shown) {  // the tile as the node shows it (the edge blending stays the head's)
      composite_overlay(overlay_->overlay, view_.tile.x, view_.tile.y, result->image.pixels.data(),
                        result->image.width, result->image.height);
    }
    protocol::TileImage image;
    image.node = node_id_;
    image.head_session = head_session_;
    image.frame_id = frame.frame_id;
    if (frame.want_image == protocol::ImageRequest::Full) {
      image.kind = protocol::ImageKind::Full;
      image.encoding = protocol::ImageEncoding::Rgba8Base64;
      image.width = result->image.width;
      image.height = result->image.height;
      image.data = std::move(result->image.pixels);
    } else {
      const double s = static_cast<double>(frame.preview_width) / view_.wall_width;
      const auto w = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::lround(view_.tile.width * s)));
      const auto h = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::lround(view_.tile.height * s)));
      const ImageRGBA8 preview = resized(result->image, w, h);
      image.kind = protocol::ImageKind::Preview;
      image.encoding = protocol::ImageEncoding::PngBase64;
      image.width = w;
      image.height = h;
      image.data = encode_png(preview);
    }
    answers_.push_back(std::move(image));
    send(answers_.back());
  }
  // Heartbeats go on between answers: only they are acknowledged, and the
  // acks are what tells this daemon its records reach the head.
}

}  // namespace voltune
