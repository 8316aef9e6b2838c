#pragma once
// The head's side of the wall: binds the event (PUB) and record (ROUTER)
// sockets, owns the one true state, runs the frame lock (frame N+1 only when
// every live node reported frame N done or failed), keeps each node's
// liveness and rejected-message counts, and hands every record to a sink.
//
// What it takes from the wire it checks against what it asked: a node's name
// belongs to the connection that claimed it (and, with CURVE, to its key);
// frame_done, frame_failed, records and tile images are accepted only for
// frames this session asked of that node, once each, and a record only when
// it describes the scene and tile that frame was asked with. Protocol in
// docs/protocol.md.
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <zmq.hpp>

#include "common/cost_model.hpp"
#include "common/metric_record.hpp"
#include "common/net/curve.hpp"
#include "common/protocol.hpp"
#include "common/result.hpp"
#include "common/wall_config.hpp"

namespace voltune {

struct NodeState {
  std::string id;
  // In the frame lock: a heartbeat named this session (so the node got our
  // welcome: our events reach it), and not lost since.
  bool live = false;
  bool joined = false;      // was live at some point of this session
  bool mismatched = false;  // speaks another protocol version
  // When a message naming it was last refused or failed to parse: a record
  // that never arrives after that is not waited for (drain_records).
  std::chrono::steady_clock::time_point last_refused{};
  std::chrono::steady_clock::time_point last_mismatch_report{};  // the last version-mismatch error published
  std::uint64_t times_lost = 0;
  std::uint64_t rejoined = 0;
  std::chrono::steady_clock::time_point last_seen{};     // last message accepted from it
  std::chrono::steady_clock::time_point last_welcome{};  // rate limit for welcomes
  std::chrono::steady_clock::time_point last_resend{};   // rate limit for frame re-requests
  // ZeroMQ routing id of the connection that holds this node's name ("":
  // none yet), and the token of the daemon whose hello claimed it: another
  // connection takes the name over only with the same token.
  std::string connection;
  std::string token;
  // How the join went, for a node that does not join: heard at all (any
  // message naming it), hellos taken from its connection, welcomes sent.
  bool heard = false;
  std::uint64_t hellos = 0;
  std::uint64_t welcomes = 0;
  std::uint64_t reconnects = 0;  // the same daemon on a new connection
  // What its latest heartbeat said it is busy with.
  std::uint64_t rendering = 0;
  std::optional<protocol::Loading> loading;
  std::chrono::steady_clock::time_point last_loading{};  // last heartbeat that said it loads
  std::uint64_t heartbeat_frame = 0;  // last_frame_id of its latest heartbeat
  std::uint64_t heard_seq = 0;        // heard_seq of its latest heartbeat
  std::uint64_t last_frame_asked = 0;
  std::uint64_t last_frame_done = 0;
  std::uint64_t frames_failed = 0;
  std::string device;
  std::string last_error;    // from the node's error reports and frame failures
  protocol::NodeStatus rejected;  // messages refused, by kind
};

struct FrameOutcome {
  std::uint64_t frame_id = 0;
  std::vector<std::string> done;   // nodes that reported the frame done
  std::vector<std::string> lost;   // nodes declared lost while waiting
  // Nodes that could not render it (frame_failed, or no answer within
  // timeouts.frame_ms), with their reason.
  std::vector<std::pair<std::string, std::string>> failed;
  double lock_ms = 0.0;            // frame published until the last frame_done arrived
  double slowest_node_ms = 0.0;    // largest frame_ms among the done nodes: the wall's frame time
  double lock_overhead_ms = 0.0;   // lock_ms - slowest_node_ms: the round trip without rendering
};

// Everything that arrives from the nodes besides the lock, for callers.
struct SessionSinks {
  std::function<void(const MetricRecord&)> record;
  std::function<void(const protocol::TileImage&)> tile_image;
  std::function<void(const std::string& node, const std::string& event)> log;  // lost, rejoined, errors
};

struct SessionOptions {
  // Run a wall that goes beyond loopback without CURVE keys (--insecure).
  bool insecure = false;
};

class WallSession {
 public:
  // Binds both sockets; fails with the endpoint when a port is taken, and
  // refuses a wall beyond loopback without CURVE keys unless insecure.
  static Result<std::unique_ptr<WallSession>> open(const WallConfig& wall, SessionSinks sinks,
                                                   SessionOptions options = {});
  ~WallSession();

  // Publishes a new state (state_seq + 1, this session's id) to every node.
  // A state the daemons would refuse (check_state) is not published: the
  // error names the field, and the session keeps its state.
  Status set_state(protocol::State state);
  // Whether the daemons take `state`: the same parse they apply (sizes,
  // the transfer function, a finite orthonormal camera, ranges).
  static Status check_state(const protocol::State& state);
  const protocol::State& state() const { return *state_; }

  // Waits until every configured node is live, or `timeout`; false on timeout
  // (the missing nodes are then not live and the wall goes on without them).
  bool wait_for_nodes(std::chrono::milliseconds timeout);

  // The frame lock without blocking (for the GUI): request_frame publishes
  // frame N (only when no frame is pending); poll_frame receives for up to
  // `timeout` and returns the outcome once every live node reported frame N
  // done or failed. A node silent for timeouts.node_lost_ms is declared lost
  // and no longer waited for (a daemon heartbeats while it loads or renders,
  // so only a dead or cut-off one falls silent); a node that answers neither
  // way within timeouts.frame_ms, not counting time it reports loading, has
  // failed the frame.
  // `refine`: a refinement pass at rest (protocol::RefinePass): the nodes
  // render the state's reference_params on one pixel lattice into the tile
  // they showed last; its records are checked against those params and carry
  // the pass, and the cost models do not learn from them.
  std::uint64_t request_frame(protocol::ImageRequest want_image = protocol::ImageRequest::None,
                              std::uint32_t preview_width = 256,
                              std::optional<protocol::RefinePass> refine = std::nullopt);
  std::optional<FrameOutcome> poll_frame(std::chrono::milliseconds timeout);
  bool frame_pending() const { return pending_.has_value(); }
  // request_frame + poll_frame until done.
  FrameOutcome run_frame(protocol::ImageRequest want_image = protocol::ImageRequest::None,
                         std::uint32_t preview_width = 256);
  void command(protocol::CommandKind command, const std::string& topic = "all");
  // The plot over the tiles of `nodes` (ids; others get it hidden if they
  // showed it), sent on each node's own topic and again when a node is
  // welcomed back. Unknown ids are an error naming them; nothing is sent then.
  Status set_overlay(const std::vector<std::string>& nodes, const PlotOverlay& overlay);
  std::uint64_t overlay_revision() const { return overlay_revision_; }
  // Keeps receiving for `duration` (records that follow frame_done, images).
  void pump(std::chrono::milliseconds duration);
  // Receives until every record of a frame up to `up_to_frame` that a node
  // reported done has arrived, or `timeout`; returns the (node, frame) pairs
  // still missing (see also records_expired()).
  std::vector<std::pair<std::string, std::uint64_t>> drain_records(std::uint64_t up_to_frame,
                                                                    std::chrono::milliseconds timeout);

  const std::vector<NodeState>& nodes() const { return nodes_; }
  // For each node not live now, why in words: never heard on any channel,
  // or heard but never answering a welcome (the head's events do not reach
  // it), or lost. Empty when every node is live.
  std::vector<std::string> join_problems() const;
  // CURVE connections the ZAP handler refused (unknown keys); 0 without CURVE.
  std::uint64_t refused_connections() const { return zap_ ? zap_->refused() : 0; }
  // Rejected messages that named no node of this wall.
  const protocol::NodeStatus& unattributed_rejections() const { return unattributed_; }
  // Records of frames reported done that never came and were given up on
  // (kept for kFrameWindow frames): they count as missing.
  std::uint64_t records_expired() const { return records_expired_; }
  std::uint64_t records_accepted() const { return records_accepted_; }
  std::size_t live_nodes() const;
  std::uint64_t next_frame_id() const { return next_frame_; }
  const std::string& session_id() const { return session_id_; }
  const WallConfig& wall() const { return wall_; }
  // Each node's cost model (common/cost_model.hpp): request_frame predicts
  // the node's time for the state asked, the node's record of that frame
  // carries the prediction as predicted_ms, then updates the model. nullptr
  // before the node's first record.
  const CostModel* cost_model(const std::string& node) const;

  // How many frames back the head still takes frame_done, records and images.
  static constexpr std::uint64_t kFrameWindow = 1024;

 private:
  // What one frame asked of whom, and what came back.
  struct AskedFrame {
    std::shared_ptr<const protocol::State> state;
    protocol::ImageRequest want_image = protocol::ImageRequest::None;
    std::uint32_t preview_width = 256;
    std::optional<protocol::RefinePass> refine;  // a refinement pass (its records carry it)
    std::set<std::string> asked, done, failed, recorded, imaged;
    std::map<std::string, std::chrono::steady_clock::time_point> done_at;  // node -> its frame_done's arrival
    std::map<std::string, double> predicted_ms;  // node -> the cost model's time for this frame, when it had one
    bool complete() const;
  };

  WallSession(const WallConfig& wall, SessionSinks sinks);
  void publish(const std::string& topic, protocol::AnyMessage body);
  // Answers one connection on the records socket (ROUTER to its DEALER).
  void reply(const std::string& connection, protocol::AnyMessage body);
  // An ack for a connection that does not hold `node`'s name, at most one
  // a heartbeat period per connection (it asks the daemon for a hello).
  void ack_stranger(const std::string& connection, const NodeState& node);
  // Receives and handles what arrives within `timeout`; returns after the first batch.
  void poll(std::chrono::milliseconds timeout);
  void receive_one(std::vector<zmq::message_t>& parts);
  void handle(const std::string& connection, const protocol::Message& message);
  // Whether `connection` may speak for `node` (claiming the name when the
  // message is a hello or heartbeat and no live connection holds it).
  // Whether `connection` may speak for `node`: it holds the name, or its
  // hello claims a name no connection holds yet, or carries the token of
  // the daemon that holds it (the same daemon on a new connection).
  bool accept_connection(NodeState& node, const std::string& connection, const protocol::Hello* hello,
                         std::string_view type);
  void on_hello(NodeState& node, const std::string& connection, const protocol::Hello& m);
  // The frame a frame_done, frame_failed, record or tile image refers to,
  // when this session asked it of `node`; otherwise counts the refusal.
  AskedFrame* asked_of(NodeState& node, std::uint64_t frame_id, std::string_view type);
  void on_heartbeat(NodeState& node, const std::string& connection, const protocol::Heartbeat& m);
  void on_frame_done(NodeState& node, const protocol::FrameDone& m);
  void on_frame_failed(NodeState& node, const protocol::FrameFailed& m);
  void on_record(NodeState& node, const protocol::Record& m);
  void on_tile_image(NodeState& node, const protocol::TileImage& m);
  void fail_node_frame(NodeState& node, std::uint64_t frame_id, const std::string& why);
  void refuse(NodeState* node, bool foreign, const std::string& why);
  void welcome(NodeState& node);
  void check_liveness();
  void check_frame_timeouts();
  bool speaks_for_itself(const zmq::message_t& msg, const protocol::Message& parsed);
  void resend_frame_if_missed();
  void forget_old_frames();
  NodeState* find(const std::string& id);
  std::size_t index_of(const NodeState& node) const;
  void log(const std::string& node, const std::string& event);

  WallConfig wall_;
  SessionSinks sinks_;
  std::string session_id_;
  zmq::context_t context_;
  std::unique_ptr<net::ZapHandler> zap_;  // with CURVE: admits only the nodes' keys
  zmq::socket_t events_;
  zmq::socket_t records_;
  bool trace_ = false;  // VOLTUNE_TRACE: log every message published
  std::uint64_t overlay_revision_ = 0;
  std::map<std::string, protocol::Overlay> overlays_;  // what each node was last sent
  std::map<std::string, std::uint64_t> topic_seq_;
  std::vector<NodeState> nodes_;
  protocol::NodeStatus unattributed_;  // rejected messages with no readable node
  std::shared_ptr<const protocol::State> state_;  // shared with the frames asked with it
  std::uint64_t next_frame_ = 1;
  std::uint64_t reply_seq_ = 0;
  std::map<std::string, std::chrono::steady_clock::time_point> stranger_acks_;  // connection -> last ack
  std::map<std::uint64_t, AskedFrame> asked_;  // frames of the last kFrameWindow still expecting answers
  std::map<std::string, double> frame_ms_;     // node -> frame_ms of the pending frame
  std::map<std::string, CostModel> cost_models_;  // node -> its cost model
  std::uint64_t records_expired_ = 0, records_accepted_ = 0;
  std::chrono::steady_clock::time_point last_state_broadcast_{};

  struct PendingFrame {
    FrameOutcome outcome;
    std::chrono::steady_clock::time_point published{}, last_done{};
    std::uint64_t published_seq = 0;  // the request's seq on topic "all"
  };
  std::optional<PendingFrame> pending_;
};

}  // namespace voltune
