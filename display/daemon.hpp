#pragma once
// The display daemon of one node: joins the head's wall over ZeroMQ, applies
// the state it broadcasts, renders its tile for every frame request, presents
// it (window) and streams one metric record per frame back. Protocol in
// docs/protocol.md; the ray caster is driven exactly as `render` drives it.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "common/protocol.hpp"
#include "common/wall_config.hpp"
#include "display/gpu_context.hpp"
#include "display/raycaster.hpp"
#include "display/reference.hpp"

namespace voltune {

class Presenter;

struct DaemonOptions {
  WallConfig wall;
  std::size_t node = 0;
  std::string reference_cache;  // empty: memory only
};

class DisplayDaemon {
 public:
  // `presenter` may be null (headless).
  DisplayDaemon(const DaemonOptions& options, GpuContext& gpu, Presenter* presenter);
  ~DisplayDaemon();

  // Runs until a quit command, SIGINT/SIGTERM, or a fatal protocol error.
  // Returns the exit code: 0 on quit, 1 on a fatal error.
  int run();

 private:
  int serve();  // the loop of run()
  void send(protocol::AnyMessage body);
  void send_hello();
  void send_heartbeat();
  void send_error(const std::string& message);
  bool handle_event(const std::string& topic, const std::string& bytes);  // false: fatal
  // Whether a head event belongs to the session this daemon joined (a fake
  // or earlier head's events are dropped, counted once per session id).
  bool of_my_session(const std::string& head_session, std::string_view type);
  void join_session(const std::string& head_session);
  void apply_state(const protocol::State& state);
  // Loads `spec` if it may be loaded on this wall; the error names why not.
  Status load_volume_for(const std::string& spec);
  void render_frame(const protocol::Frame& frame);
  void fail_frame(const protocol::Frame& frame, const std::string& why);
  void capture_reference();
  std::string reference_key() const;

  DaemonOptions options_;
  GpuContext& gpu_;
  Presenter* presenter_;
  std::unique_ptr<RayCaster> caster_;
  ReferenceCache references_;
  std::string node_id_;
  TileView view_;

  zmq::context_t context_;
  zmq::socket_t events_;
  zmq::socket_t records_;
  bool trace_ = false;  // VOLTUNE_TRACE: log every message sent and received
  std::uint64_t send_seq_ = 0;

  std::optional<protocol::State> state_;  // of head_session_ only
  std::optional<protocol::Overlay> overlay_;  // the plot over this tile, of head_session_ only
  std::string loaded_volume_;
  std::optional<std::pair<std::int64_t, std::uintmax_t>> loaded_stamp_;  // a file volume's mtime and size
  std::string volume_error_;  // why the state's volume could not be loaded
  std::string head_session_;
  std::uint64_t last_frame_id_ = 0;
  std::optional<protocol::Frame> pending_frame_;  // waiting for its state
  protocol::NodeStatus status_;
  std::set<std::string> foreign_sessions_;  // head sessions whose events were dropped (bounded)
  std::chrono::steady_clock::time_point last_head_event_{};
  bool quit_ = false;
};

}  // namespace voltune
