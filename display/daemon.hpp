#pragma once
// The display daemon of one node: joins the head's wall over ZeroMQ, applies
// the state it broadcasts, renders its tile for every frame request, presents
// it (window) and streams one metric record per frame back. Protocol in
// docs/protocol.md; the ray caster is driven exactly as `render` drives it.
//
// It heals its own join: a records path that leads nowhere (connected to
// itself, a stale peer, dropped one way) shows as head events arriving while
// nothing sent is answered; the daemon then replaces its records socket
// (display/join_watch.hpp). Long work (a volume load, a frame) runs on a
// worker thread while the loop keeps heartbeating, saying what it is busy with.
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <future>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "common/log_limiter.hpp"
#include "common/protocol.hpp"
#include "common/wall_config.hpp"
#include "display/background_reference.hpp"
#include "display/connection_monitor.hpp"
#include "display/gpu_context.hpp"
#include "display/join_watch.hpp"
#include "display/raycaster.hpp"
#include "display/reference.hpp"

namespace voltune {

class Presenter;

struct DaemonOptions {
  WallConfig wall;
  std::size_t node = 0;
  std::string reference_cache;  // empty: memory only
  std::string token;            // protocol::is_token(); empty: a new one
  // Exit when this process ends (0: never): daemons started by a test or by
  // `voltune-head --local/--demo` must not outlive what started them.
  pid_t exit_with = 0;
};

class DisplayDaemon {
 public:
  // `presenter` may be null (headless).
  DisplayDaemon(const DaemonOptions& options, GpuContext& gpu, Presenter* presenter);
  ~DisplayDaemon();

  // Runs until a quit command, SIGINT/SIGTERM, the end of `exit_with`, or a
  // fatal protocol error. Returns the exit code: 0 on quit, 1 on a fatal error.
  int run();

 private:
  int serve();  // the loop of run()
  void open_records_socket();
  // Replaces the records socket with a new connection (new routing id); `why` is logged.
  void reconnect_records(const std::string& why);
  void send(protocol::AnyMessage body);
  void send_liveness();  // hello or heartbeat, whichever the join needs
  void send_hello();
  void send_heartbeat();
  void send_error(const std::string& message);
  void log_limited(const std::string& kind, const std::string& text);
  // Reads the head's answers on the records socket (acks) and what else
  // arrives there (our own messages, when connected to ourselves).
  void read_replies();
  void check_join(std::chrono::steady_clock::time_point now);
  bool handle_event(const std::string& topic, const std::string& bytes);  // false: fatal
  // Whether a head event belongs to the session this daemon joined (a fake
  // or earlier head's events are dropped, counted once per session id).
  bool of_my_session(const std::string& head_session, std::string_view type);
  void join_session(const std::string& head_session);
  void apply_state(const protocol::State& state);
  // Loads `spec` if it may be loaded on this wall (on a worker thread: the
  // loop heartbeats meanwhile); the error names why not.
  Status load_volume_for(const std::string& spec);
  void render_frame(const protocol::Frame& frame);
  void fail_frame(const protocol::Frame& frame, const std::string& why);
  // Sends the answers of the last frame again (the head asked it again: they were lost).
  void resend_answers(const protocol::Frame& frame);
  void capture_reference();
  std::string reference_key() const;
  // After a state: starts the background reference of the followed view
  // when the state shows it (same camera and reference params) with a TF
  // whose reference is not cached; drops one of a TF no longer shown.
  void plan_background_reference();
  // One band of the background reference, between frames; stores it when done.
  void render_background_band();
  // Waits for `work` while sending heartbeats every heartbeat period; a stop
  // signal or the end of exit_with ends the process at once (the worker
  // cannot be interrupted, and nothing it does must be waited for).
  template <class T>
  T wait_busy(std::future<T>& work, const std::string& what);
  bool parent_gone();

  DaemonOptions options_;
  GpuContext& gpu_;
  Presenter* presenter_;
  std::unique_ptr<RayCaster> caster_;
  ReferenceCache references_;
  std::string node_id_;
  std::string token_;
  TileView view_;

  zmq::context_t context_;
  zmq::socket_t events_;
  zmq::socket_t records_;
  std::unique_ptr<ConnectionMonitor> events_monitor_, records_monitor_;
  std::uint64_t records_generation_ = 0;  // how many records sockets so far (monitor names)
  bool trace_ = false;  // VOLTUNE_TRACE: log every message sent and received
  std::uint64_t send_seq_ = 0;
  JoinWatch watch_;
  LogLimiter log_limits_;
  std::string acked_session_;  // session of the last ack holding our name on this connection
  std::string heard_session_;  // session of the latest head event
  int pidfd_ = -1;             // of exit_with, when the kernel has pidfds

  std::optional<protocol::State> state_;  // of head_session_ only
  std::optional<protocol::Overlay> overlay_;  // the plot over this tile, of head_session_ only
  std::string loaded_volume_;
  std::optional<std::pair<std::int64_t, std::uintmax_t>> loaded_stamp_;  // a file volume's mtime and size
  std::string volume_error_;  // why the state's volume could not be loaded
  std::string head_session_;
  std::uint64_t last_frame_id_ = 0;
  std::optional<protocol::Frame> pending_frame_;  // waiting for its state
  // The view of the last reference captured: when the TF changes while the
  // state shows that view, the new TF's reference follows in the background.
  struct FollowedView {
    Camera camera;
    RenderParams reference_params;
  };
  std::optional<FollowedView> followed_;
  std::optional<BackgroundReference> background_;  // one at a time
  double last_frame_ms_ = 0.0;  // how long a band may take (a band delays the next frame by that much at most)
  bool band_owed_ = false;      // a frame was answered since the last band
  // What was sent for the last frame answered, to send again when the head
  // asks that frame again (its answer was lost on the way).
  std::uint64_t answered_frame_ = 0;
  std::vector<protocol::AnyMessage> answers_;
  std::uint64_t rendering_ = 0;              // frame on the worker thread now
  std::uint64_t heard_seq_ = 0;              // seq of the last "all" message of our session handled
  std::optional<protocol::Loading> loading_;  // volume load on the worker thread now
  std::chrono::steady_clock::time_point loading_since_{};
  protocol::NodeStatus status_;
  std::set<std::string> foreign_sessions_;  // head sessions whose events were dropped (bounded)
  std::chrono::steady_clock::time_point last_head_event_{};
  std::chrono::steady_clock::time_point last_liveness_{};
  bool quit_ = false;
};

}  // namespace voltune
