#include "head/wall/session.hpp"

#include <unistd.h>

#include <algorithm>
#include <cassert>
#include <cstdlib>
#include <random>

#include <zmq_addon.hpp>

namespace voltune {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

std::string new_session_id() {
  std::random_device rd;
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%d-%08x%08x", static_cast<int>(getpid()), rd(), rd());
  return buf;
}

// How often the full state goes out on "all" for late joiners.
constexpr milliseconds kStateRebroadcast{1000};
// Rejections logged per node in full before only every 1000th is: a flood of
// forged messages must not flood the log (they are all counted).
constexpr std::uint64_t kRejectionsLogged = 20;

bool worth_logging(std::uint64_t nth_rejection) {
  return nth_rejection <= kRejectionsLogged || nth_rejection % 1000 == 0;
}

std::string frame_text(std::uint64_t id) { return "frame " + std::to_string(id); }

}  // namespace

bool WallSession::AskedFrame::complete() const {
  // Every node asked answered, every record of a done frame is in, and the
  // images asked for arrived.
  if (done.size() + failed.size() < asked.size() || recorded.size() < done.size()) return false;
  return want_image == protocol::ImageRequest::None || imaged.size() >= done.size();
}

Result<std::unique_ptr<WallSession>> WallSession::open(const WallConfig& wall, SessionSinks sinks,
                                                       SessionOptions options) {
  if (auto s = check_transport_security(wall, options.insecure, "wall '" + wall.name + "'"); !s) return s.error();
  auto session = std::unique_ptr<WallSession>(new WallSession(wall, std::move(sinks)));
  if (wall.head.curve) {
    std::map<std::string, std::string> allowed;
    for (const auto& n : wall.nodes) allowed[n.curve->public_key] = n.id;
    session->zap_ = std::make_unique<net::ZapHandler>(session->context_, allowed);
    for (auto* socket : {&session->events_, &session->records_}) {
      if (auto s = net::make_curve_server(*socket, *wall.head.curve); !s) return s.error();
    }
  }
  for (auto [socket, endpoint] : {std::pair{&session->events_, head_event_bind_endpoint(wall)},
                                  std::pair{&session->records_, head_record_bind_endpoint(wall)}}) {
    try {
      socket->bind(endpoint);
    } catch (const zmq::error_t& e) {
      return make_error("cannot bind " + endpoint + ": " + e.what() +
                        (e.num() == EADDRINUSE ? " (another head, or another program, holds the port)" : ""));
    }
  }
  return session;
}

WallSession::WallSession(const WallConfig& wall, SessionSinks sinks)
    : wall_(wall),
      sinks_(std::move(sinks)),
      session_id_(new_session_id()),
      context_(1),
      events_(context_, zmq::socket_type::pub),
      records_(context_, zmq::socket_type::router),
      trace_(std::getenv("VOLTUNE_TRACE") != nullptr) {
  events_.set(zmq::sockopt::linger, 500);
  // Per subscriber: a daemon in the frame lock is never more than a few
  // frames and state broadcasts behind, while a subscriber that never reads
  // (anyone may subscribe without CURVE) would otherwise hold head memory
  // without bound. Past 256 messages (and a 256 KiB kernel buffer) ZeroMQ
  // drops that subscriber's messages; a daemon sees the gap in seq, and the
  // state broadcast heals it.
  events_.set(zmq::sockopt::sndhwm, 256);
  events_.set(zmq::sockopt::sndbuf, 256 * 1024);
  records_.set(zmq::sockopt::linger, 0);
  records_.set(zmq::sockopt::rcvhwm, 100000);
  // Daemons name their connection (a random routing id of their own). No
  // handover: a second connection with a live one's routing id is ignored by
  // ZeroMQ (anyone who reads the plaintext greeting knows the id); a daemon
  // whose connection went bad opens a new one and says hello with its token.
  records_.set(zmq::sockopt::router_handover, false);
  // A message larger than any valid one is dropped by ZeroMQ before it is
  // even buffered: a flood of huge frames cannot exhaust the head's memory.
  records_.set(zmq::sockopt::maxmsgsize, static_cast<std::int64_t>(protocol::kMaxTileImageBytes));
  for (const auto& n : wall.nodes) {
    NodeState s;
    s.id = n.id;
    nodes_.push_back(s);
  }
  protocol::State initial;
  initial.head_session = session_id_;
  state_ = std::make_shared<const protocol::State>(std::move(initial));
}

WallSession::~WallSession() = default;

void WallSession::log(const std::string& node, const std::string& event) {
  if (sinks_.log) sinks_.log(node, event);
}

NodeState* WallSession::find(const std::string& id) {
  for (auto& n : nodes_) {
    if (n.id == id) return &n;
  }
  return nullptr;
}

std::size_t WallSession::index_of(const NodeState& node) const {
  return static_cast<std::size_t>(&node - nodes_.data());
}

std::vector<std::string> WallSession::join_problems() const {
  std::vector<std::string> out;
  const std::string records = head_record_bind_endpoint(wall_), events = head_event_bind_endpoint(wall_);
  for (const auto& n : nodes_) {
    if (n.live) continue;
    if (!n.heard) {
      out.push_back(n.id + ": never heard: no message naming it reached " + records +
                    " (is its daemon running? can it reach the head's address?)");
    } else if (n.connection.empty()) {
      out.push_back(n.id + ": heard, but never from a connection that may speak for it (another daemon holds the "
                           "name, or only heartbeats of an earlier head came)");
    } else if (!n.joined) {
      out.push_back(n.id + ": heard (" + std::to_string(n.hellos) + " hellos) but it never answered any of " +
                    std::to_string(n.welcomes) + " welcomes: the head's events on " + events +
                    " do not reach it (a firewall, or another program on that port?)");
    } else {
      out.push_back(n.id + ": lost (" + std::to_string(n.times_lost) + " times), silent for " +
                    std::to_string(static_cast<long>(ms_between(n.last_seen, Clock::now()))) + " ms");
    }
  }
  // A daemon with keys this wall does not list never gets past the handshake:
  // it would show only as "never heard" without this.
  if (zap_ && zap_->refused() > 0) {
    out.push_back(std::to_string(zap_->refused()) + " CURVE handshake(s) refused for a key the wall does not list, "
                  "the last " + zap_->last_refusal() +
                  ": a daemon started with another wall file's keys (or no keys), or a stranger");
  }
  return out;
}

std::size_t WallSession::live_nodes() const {
  return static_cast<std::size_t>(std::count_if(nodes_.begin(), nodes_.end(), [](const NodeState& n) { return n.live; }));
}

void WallSession::publish(const std::string& topic, protocol::AnyMessage body) {
  const std::string bytes = protocol::encode({++topic_seq_[topic], std::move(body)});
  if (trace_) log("head", "publish on '" + topic + "': " + bytes.substr(0, 160));
  events_.send(zmq::buffer(topic), zmq::send_flags::sndmore);
  events_.send(zmq::buffer(bytes), zmq::send_flags::none);
}

Status WallSession::check_state(const protocol::State& state) {
  protocol::State probe = state;
  if (probe.head_session.empty()) probe.head_session = "check";
  const auto parsed = protocol::parse_message(protocol::encode({1, probe}), "state", protocol::Channel::Events);
  if (!parsed) return make_error(parsed.error().message + " (the display daemons would refuse this state)");
  return ok_status();
}

Status WallSession::set_state(protocol::State state) {
  state.head_session = session_id_;
  state.state_seq = state_->state_seq + 1;
  if (auto s = check_state(state); !s) return s;
  state_ = std::make_shared<const protocol::State>(std::move(state));
  publish(std::string(protocol::kTopicAll), *state_);
  last_state_broadcast_ = Clock::now();
  return ok_status();
}

void WallSession::reply(const std::string& connection, protocol::AnyMessage body) {
  const std::string bytes = protocol::encode({++reply_seq_, std::move(body)});
  // Not routable (the connection is gone): ZeroMQ drops it, which is right.
  records_.send(zmq::buffer(connection), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
  records_.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
}

void WallSession::ack_stranger(const std::string& connection, const NodeState& node) {
  const auto now = Clock::now();
  auto& last = stranger_acks_[connection];
  if (now - last < milliseconds(wall_.timeouts.heartbeat_ms)) return;
  last = now;
  if (stranger_acks_.size() > 4096) {  // forgotten after a while: a flood of new ids stays bounded
    for (auto it = stranger_acks_.begin(); it != stranger_acks_.end();) {
      it = now - it->second > milliseconds(10'000) ? stranger_acks_.erase(it) : std::next(it);
    }
  }
  reply(connection, protocol::Ack{node.id, session_id_, false});
}

void WallSession::welcome(NodeState& node) {
  node.last_welcome = Clock::now();
  ++node.welcomes;
  publish(node.id, protocol::Welcome{node.id, session_id_});
  if (state_->state_seq > 0) publish(node.id, *state_);
  if (auto o = overlays_.find(node.id); o != overlays_.end()) publish(node.id, o->second);
}

Status WallSession::set_overlay(const std::vector<std::string>& nodes, const PlotOverlay& overlay) {
  for (const std::string& id : nodes) {
    if (std::none_of(wall_.nodes.begin(), wall_.nodes.end(), [&](const NodeConfig& n) { return n.id == id; })) {
      return make_error("plot_on: no node '" + id + "' in the wall");
    }
  }
  if (auto s = validate_overlay(overlay, "plot overlay"); !s) return s;
  ++overlay_revision_;
  for (const NodeConfig& n : wall_.nodes) {
    const bool on = std::find(nodes.begin(), nodes.end(), n.id) != nodes.end();
    if (!on && !overlays_.contains(n.id)) continue;  // never shown there: nothing to take back
    protocol::Overlay m{session_id_, overlay_revision_, on ? overlay : PlotOverlay{}};
    publish(n.id, m);
    if (on) overlays_[n.id] = std::move(m);
    else overlays_.erase(n.id);
  }
  return ok_status();
}

void WallSession::command(protocol::CommandKind command, const std::string& topic) {
  publish(topic, protocol::Command{session_id_, command});
}

void WallSession::refuse(NodeState* node, bool foreign, const std::string& why) {
  protocol::NodeStatus& status = node != nullptr ? node->rejected : unattributed_;
  if (node != nullptr) node->last_refused = Clock::now();
  if (foreign) status.count_foreign(why);
  else status.count_unasked(why);
  const std::uint64_t n = foreign ? status.foreign : status.unasked;
  if (worth_logging(n)) {
    log(node != nullptr ? node->id : "?", "refused (" + std::to_string(n) + (foreign ? " foreign" : " unasked") +
                                              " so far): " + why);
  }
}

bool WallSession::accept_connection(NodeState& node, const std::string& connection, const protocol::Hello* hello,
                                    std::string_view type) {
  if (node.connection == connection) return true;
  // The first hello of the session claims the name; after that only the
  // same daemon (its token) takes it to a new connection, lost or not: a
  // lost node's name is not free for the next program that asks.
  if (hello != nullptr && node.connection.empty()) {
    node.connection = connection;
    node.token = hello->token;
    return true;
  }
  if (hello != nullptr && hello->token == node.token) {
    ++node.reconnects;
    log(node.id, "the same daemon on a new connection (" + std::to_string(node.reconnects) + " so far)");
    node.connection = connection;
    return true;
  }
  refuse(&node, true,
         "a '" + std::string(type) + "' naming node '" + node.id + "' from a connection other than the one that " +
             (hello != nullptr ? "holds its name, with another daemon's token" : "holds its name"));
  return false;
}

void WallSession::on_hello(NodeState& node, const std::string& connection, const protocol::Hello& m) {
  node.last_seen = Clock::now();
  ++node.hellos;
  if (node.device != m.device) log(node.id, "hello from " + m.device);
  node.device = m.device;
  reply(connection, protocol::Ack{node.id, session_id_, true});
  // Repeated hellos (a daemon that waited for a head queued them, or its
  // welcome is on its way) get one welcome a heartbeat period.
  if (node.welcomes == 0 || Clock::now() - node.last_welcome >= milliseconds(wall_.timeouts.heartbeat_ms)) welcome(node);
}

// handle() has refused answers of other sessions already.
WallSession::AskedFrame* WallSession::asked_of(NodeState& node, std::uint64_t frame_id, std::string_view type) {
  const std::string what = "a '" + std::string(type) + "' for " + frame_text(frame_id);
  const auto it = asked_.find(frame_id);
  if (it == asked_.end() || it->second.asked.count(node.id) == 0) {
    refuse(&node, false,
           what + (frame_id >= next_frame_ ? ", which this head has not asked for"
                                           : ", which this head did not ask of this node (or no longer expects)"));
    return nullptr;
  }
  return &it->second;
}

void WallSession::on_heartbeat(NodeState& node, const std::string& connection, const protocol::Heartbeat& m) {
  node.rendering = m.rendering;
  node.loading = m.loading;
  if (m.loading) node.last_loading = Clock::now();
  if (m.head_session != session_id_) {
    // Our welcome is still on its way (or was lost): the same again.
    node.last_seen = Clock::now();
    reply(connection, protocol::Ack{node.id, session_id_, true});
    if (Clock::now() - node.last_welcome >= milliseconds(wall_.timeouts.heartbeat_ms)) welcome(node);
    return;
  }
  if (m.state_seq > state_->state_seq || m.last_frame_id > node.last_frame_asked) {
    refuse(&node, false,
           "a heartbeat claiming state " + std::to_string(m.state_seq) + " and " + frame_text(m.last_frame_id) +
               ", but this head sent state " + std::to_string(state_->state_seq) + " and asked it up to " +
               frame_text(node.last_frame_asked));
    return;
  }
  node.last_seen = Clock::now();
  node.heartbeat_frame = m.last_frame_id;
  node.heard_seq = m.heard_seq;
  reply(connection, protocol::Ack{node.id, session_id_, true});
  if (!node.live) {
    node.live = true;
    const bool again = node.joined;
    node.joined = true;
    if (again) ++node.rejoined;
    log(node.id, again ? "rejoined"
                       : "joined" + (node.hellos > 1 ? " (after " + std::to_string(node.hellos) + " hellos)" : std::string()));
  }
  if (m.state_seq < state_->state_seq) publish(node.id, *state_);  // it missed a state
}

void WallSession::on_frame_done(NodeState& node, const protocol::FrameDone& m) {
  AskedFrame* f = asked_of(node, m.frame_id, protocol::FrameDone::kType);
  if (f == nullptr) return;
  if (f->done.count(node.id) != 0 || f->failed.count(node.id) != 0) {
    refuse(&node, false, "a second answer for " + frame_text(m.frame_id));
    return;
  }
  if (m.state_seq != f->state->state_seq) {
    refuse(&node, false, frame_text(m.frame_id) + " rendered with state " + std::to_string(m.state_seq) +
                             ", asked with state " + std::to_string(f->state->state_seq));
    return;
  }
  node.last_seen = Clock::now();
  f->done.insert(node.id);
  f->done_at[node.id] = Clock::now();
  node.last_frame_done = std::max(node.last_frame_done, m.frame_id);
  if (pending_ && m.frame_id == pending_->outcome.frame_id) frame_ms_[node.id] = m.frame_ms;
}

void WallSession::on_frame_failed(NodeState& node, const protocol::FrameFailed& m) {
  AskedFrame* f = asked_of(node, m.frame_id, protocol::FrameFailed::kType);
  if (f == nullptr) return;
  if (f->done.count(node.id) != 0 || f->failed.count(node.id) != 0) {
    refuse(&node, false, "a second answer for " + frame_text(m.frame_id));
    return;
  }
  node.last_seen = Clock::now();
  fail_node_frame(node, m.frame_id, m.message);
}

void WallSession::fail_node_frame(NodeState& node, std::uint64_t frame_id, const std::string& why) {
  asked_.at(frame_id).failed.insert(node.id);
  ++node.frames_failed;
  node.last_error = why;
  log(node.id, "cannot render " + frame_text(frame_id) + ": " + why);
  if (pending_ && pending_->outcome.frame_id == frame_id) pending_->outcome.failed.emplace_back(node.id, why);
}

namespace {

// Why a record does not describe what frame `state` asked of tile `view`
// ("" when it does). JSON forms compare exactly: doubles survive the trip.
std::string record_mismatch(const MetricRecord& r, const protocol::State& state, const TileView& view,
                            const std::optional<protocol::RefinePass>& refine) {
  const std::optional<std::uint64_t> pass = refine ? std::optional<std::uint64_t>(refine->pass) : std::nullopt;
  const std::optional<std::uint64_t> passes =
      refine ? std::optional<std::uint64_t>(std::uint64_t{refine->stride} * refine->stride) : std::nullopt;
  if (r.refine_pass != pass || r.refine_passes != passes) return "a refinement pass other than the one asked";
  const RenderParams& asked = refine ? state.reference_params : state.params;
  if (r.volume != state.volume) return "volume '" + r.volume + "', asked '" + state.volume + "'";
  if (r.transfer_function != state.transfer_function.name) {
    return "transfer function '" + r.transfer_function + "', asked '" + state.transfer_function.name + "'";
  }
  if (r.params.to_json() != asked.to_json()) return "params " + r.params.to_json().dump() + ", asked " +
                                                    asked.to_json().dump();
  if (r.camera.to_json() != state.camera.to_json()) return "a camera other than the one asked";
  if (r.view.wall_width != view.wall_width || r.view.wall_height != view.wall_height || !(r.view.tile == view.tile)) {
    return "a tile other than this node's";
  }
  return {};
}

}  // namespace

void WallSession::on_record(NodeState& node, const protocol::Record& m) {
  AskedFrame* f = asked_of(node, m.frame_id, protocol::Record::kType);
  if (f == nullptr) return;
  if (f->done.count(node.id) == 0) {
    refuse(&node, false, "a record for " + frame_text(m.frame_id) + " before (or without) its frame_done");
    return;
  }
  if (f->recorded.count(node.id) != 0) {
    refuse(&node, false, "a second record for " + frame_text(m.frame_id));
    return;
  }
  if (const std::string why = record_mismatch(m.record, *f->state, tile_view(wall_, index_of(node)), f->refine); !why.empty()) {
    refuse(&node, false, "the record of " + frame_text(m.frame_id) + " says " + why);
    return;
  }
  node.last_seen = Clock::now();
  f->recorded.insert(node.id);
  ++records_accepted_;
  // The prediction made when the frame was asked (the node's own value, if
  // it sent one, is not the head's and is replaced), then the model learns
  // from the frame (a record without counters or time is ignored by it).
  MetricRecord record = m.record;
  const auto predicted = f->predicted_ms.find(node.id);
  record.predicted_ms = predicted != f->predicted_ms.end() ? std::optional<double>(predicted->second) : std::nullopt;
  // A pass renders a fraction of the tile at settings the model's counts do
  // not describe (no margin, a lattice): it learns from the state's frames only.
  if (!f->refine) (void)cost_models_[node.id].observe(record);
  if (sinks_.record) sinks_.record(record);
}

const CostModel* WallSession::cost_model(const std::string& node) const {
  const auto it = cost_models_.find(node);
  return it != cost_models_.end() ? &it->second : nullptr;
}

void WallSession::on_tile_image(NodeState& node, const protocol::TileImage& m) {
  AskedFrame* f = asked_of(node, m.frame_id, protocol::TileImage::kType);
  if (f == nullptr) return;
  const PixelRect& tile = wall_.nodes[index_of(node)].tile;
  const bool full = f->want_image == protocol::ImageRequest::Full;
  std::uint32_t w = tile.width, h = tile.height;
  if (!full) {
    const double s = static_cast<double>(f->preview_width) / wall_.wall_width;
    w = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::lround(tile.width * s)));
    h = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::lround(tile.height * s)));
  }
  std::string why;
  if (f->want_image == protocol::ImageRequest::None) why = "no image was asked with it";
  else if (f->done.count(node.id) == 0) why = "it came before (or without) the frame_done";
  else if (f->imaged.count(node.id) != 0) why = "it is the second one";
  else if ((m.kind == protocol::ImageKind::Full) != full) why = "it is not the kind asked";
  else if (m.width != w || m.height != h) {
    why = std::to_string(m.width) + "x" + std::to_string(m.height) + " is not the " + std::to_string(w) + "x" +
          std::to_string(h) + " asked";
  }
  if (!why.empty()) {
    refuse(&node, false, "a tile image for " + frame_text(m.frame_id) + ": " + why);
    return;
  }
  node.last_seen = Clock::now();
  f->imaged.insert(node.id);
  if (sinks_.tile_image) sinks_.tile_image(m);
}

void WallSession::handle(const std::string& connection, const protocol::Message& message) {
  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (!requires { m.node; }) {
          return;  // head-sent types do not parse on the records socket
        } else {
          NodeState* node = find(m.node);
          if (node == nullptr) {
            unattributed_.malformed++;
            unattributed_.last_error = "message from unknown node '" + m.node + "'";
            if (worth_logging(unattributed_.rejected())) log(m.node, "not a node of this wall; ignored");
            return;
          }
          node->heard = true;
          // Only a hello claims a name (a heartbeat proves nothing about who
          // sends it: anyone may read the session off the events socket). A
          // daemon of an earlier head heartbeating on a connection we do not
          // know is asked for a hello by an ack that does not hold the name.
          if constexpr (std::is_same_v<T, protocol::Heartbeat>) {
            if (node->connection != connection && node->connection.empty()) {
              ack_stranger(connection, *node);
              return;
            }
          }
          // Answers to another head's frames (a daemon's backlog reaching a
          // new head first) are stale, whoever sends them.
          if constexpr (requires { m.frame_id; }) {
            if (m.head_session != session_id_) {
              refuse(node, false, "a '" + std::string(T::kType) + "' for " + frame_text(m.frame_id) +
                                      " of head session '" + m.head_session.substr(0, 64) + "', not this one");
              return;
            }
          }
          const protocol::Hello* hello = nullptr;
          if constexpr (std::is_same_v<T, protocol::Hello>) hello = &m;
          if (!accept_connection(*node, connection, hello, T::kType)) {
            if constexpr (std::is_same_v<T, protocol::Heartbeat>) ack_stranger(connection, *node);
            return;
          }
          if constexpr (std::is_same_v<T, protocol::Hello>) {
            on_hello(*node, connection, m);
          } else if constexpr (std::is_same_v<T, protocol::Heartbeat>) {
            on_heartbeat(*node, connection, m);
          } else if constexpr (std::is_same_v<T, protocol::FrameDone>) {
            on_frame_done(*node, m);
          } else if constexpr (std::is_same_v<T, protocol::FrameFailed>) {
            on_frame_failed(*node, m);
          } else if constexpr (std::is_same_v<T, protocol::Record>) {
            on_record(*node, m);
          } else if constexpr (std::is_same_v<T, protocol::TileImage>) {
            on_tile_image(*node, m);
          } else if constexpr (std::is_same_v<T, protocol::ErrorReport>) {
            node->last_seen = Clock::now();
            node->last_error = m.message;
            log(node->id, "error: " + m.message);
          }
        }
      },
      message.body);
}

void WallSession::receive_one(std::vector<zmq::message_t>& parts) {
  // ROUTER: [routing id of the connection, the message]. Anything else is not
  // a daemon speaking.
  if (parts.size() != 2) {
    unattributed_.malformed++;
    unattributed_.last_error = "a records message of " + std::to_string(parts.size() - 1) + " frames, expected 1";
    if (worth_logging(unattributed_.rejected())) log("?", "rejected: " + unattributed_.last_error);
    return;
  }
  const std::string connection = parts[0].to_string();
  const zmq::message_t& msg = parts[1];
  auto parsed = protocol::parse_message(msg.to_string_view(), "records socket", protocol::Channel::Records);
  if (!parsed) {
    const protocol::ProtocolError& e = parsed.error();
    NodeState* node = find(e.node);
    protocol::NodeStatus& status = node != nullptr ? node->rejected : unattributed_;
    if (node != nullptr) node->last_refused = Clock::now();
    status.count(e);
    if (worth_logging(status.rejected())) log(e.node.empty() ? "?" : e.node, "rejected: " + e.message);
    if (e.kind == protocol::ProtocolErrorKind::VersionMismatch && node != nullptr) {
      // Tell the node why it cannot join (it also sees our version on every
      // event). Unauthenticated bytes never evict a node, though: a daemon
      // of another version simply never gets into the lock, since none of
      // its heartbeats parse.
      node->mismatched = true;
      // Once a second at most: forged messages must not make the head flood
      // the node's topic (nor the daemon's log).
      if (Clock::now() - node->last_mismatch_report >= milliseconds(1000)) {
        node->last_mismatch_report = Clock::now();
        publish(node->id, protocol::ErrorReport{node->id, protocol::version_mismatch_text(
                                                              e.peer_version, "node '" + node->id + "'", "head")});
      }
    }
    return;
  }
  if (wall_.head.curve && !speaks_for_itself(msg, *parsed)) return;
  handle(connection, *parsed);
}

void WallSession::poll(milliseconds timeout) {
  zmq::pollitem_t items[] = {{static_cast<void*>(records_), 0, ZMQ_POLLIN, 0}};
  try {
    zmq::poll(items, 1, timeout);
  } catch (const zmq::error_t& e) {
    if (e.num() != EINTR) throw;  // a signal: the caller's loop decides
    return;
  }
  if ((items[0].revents & ZMQ_POLLIN) != 0) {
    // Drain what is queued, then return to the caller's loop.
    for (int i = 0; i < 1000; ++i) {
      std::vector<zmq::message_t> parts;
      if (!zmq::recv_multipart(records_, std::back_inserter(parts), zmq::recv_flags::dontwait)) break;
      receive_one(parts);
    }
  }
  // Every loop that reads (frames, waits, pumps) also notices silence.
  check_liveness();
  if (Clock::now() - last_state_broadcast_ >= kStateRebroadcast && state_->state_seq > 0) {
    publish(std::string(protocol::kTopicAll), *state_);
    last_state_broadcast_ = Clock::now();
  }
}

bool WallSession::speaks_for_itself(const zmq::message_t& msg, const protocol::Message& parsed) {
  // With CURVE, the ZAP handler named the connection after the node whose
  // key it holds: a node must not speak for another.
  std::string claimed;
  std::visit([&](const auto& m) {
    if constexpr (requires { m.node; }) claimed = m.node;
  }, parsed.body);
  const char* user = zmq_msg_gets(msg.handle(), "User-Id");
  if (user != nullptr && claimed == user) return true;
  refuse(find(user != nullptr ? user : ""), true,
         "a message naming node '" + claimed + "' from the key of '" + (user != nullptr ? user : "?") + "'");
  return false;
}

void WallSession::check_liveness() {
  const auto now = Clock::now();
  const milliseconds silence_limit(wall_.timeouts.node_lost_ms);
  for (auto& n : nodes_) {
    if (n.live && now - n.last_seen > silence_limit) {
      n.live = false;
      ++n.times_lost;
      log(n.id, "lost: silent for " + std::to_string(static_cast<long>(ms_between(n.last_seen, now))) + " ms");
    }
  }
}

void WallSession::check_frame_timeouts() {
  if (!pending_) return;
  const auto now = Clock::now();
  const milliseconds limit(wall_.timeouts.frame_ms);
  if (now - pending_->published < limit) return;
  AskedFrame& f = asked_.at(pending_->outcome.frame_id);
  for (auto& n : nodes_) {
    if (!n.live || f.asked.count(n.id) == 0 || f.done.count(n.id) != 0 || f.failed.count(n.id) != 0) continue;
    // Time it said it was loading the volume does not count against it.
    if (now - std::max(pending_->published, n.last_loading) < limit) continue;
    fail_node_frame(n, pending_->outcome.frame_id,
                    "no answer within timeouts.frame_ms (" + std::to_string(wall_.timeouts.frame_ms) +
                        " ms) though the node is alive");
    // It leaves the lock (heartbeats alone must not hold the wall); its next
    // heartbeat brings it back for the next frame.
    n.live = false;
    ++n.times_lost;
  }
}

bool WallSession::wait_for_nodes(milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    if (live_nodes() == nodes_.size()) return true;
    poll(milliseconds(20));
  }
  return live_nodes() == nodes_.size();
}

void WallSession::pump(milliseconds duration) {
  const auto deadline = Clock::now() + duration;
  while (Clock::now() < deadline) {
    poll(std::chrono::duration_cast<milliseconds>(deadline - Clock::now()) + milliseconds(1));
  }
}

std::uint64_t WallSession::request_frame(protocol::ImageRequest want_image, std::uint32_t preview_width,
                                         std::optional<protocol::RefinePass> refine) {
  assert(!pending_);
  PendingFrame p;
  p.outcome.frame_id = next_frame_++;
  frame_ms_.clear();
  // A fresh silence window starts with the request: the nodes were busy
  // with its predecessors until now.
  p.published = Clock::now();
  p.last_done = p.published;
  AskedFrame asked;
  asked.state = state_;
  asked.want_image = want_image;
  asked.preview_width = std::clamp(preview_width, 1u, protocol::kMaxPreviewWidth);
  asked.refine = refine;
  for (auto& n : nodes_) {
    if (!n.live) continue;
    n.last_seen = std::max(n.last_seen, p.published);
    n.last_frame_asked = p.outcome.frame_id;
    asked.asked.insert(n.id);
    if (const auto model = cost_models_.find(n.id); model != cost_models_.end() && !refine) {
      if (auto predicted = model->second.predict(state_->params, tile_view(wall_, index_of(n)))) {
        asked.predicted_ms[n.id] = predicted->ms;
      }
    }
  }
  publish(std::string(protocol::kTopicAll), protocol::Frame{session_id_, p.outcome.frame_id, state_->state_seq,
                                                           want_image, asked.preview_width, refine});
  p.published_seq = topic_seq_[std::string(protocol::kTopicAll)];
  asked_.emplace(p.outcome.frame_id, std::move(asked));
  pending_ = std::move(p);
  return pending_->outcome.frame_id;
}

std::optional<FrameOutcome> WallSession::poll_frame(milliseconds timeout) {
  if (!pending_) return std::nullopt;
  const std::uint64_t id = pending_->outcome.frame_id;
  const auto deadline = Clock::now() + timeout;
  while (true) {
    poll(milliseconds(std::clamp<long>(std::chrono::duration_cast<milliseconds>(deadline - Clock::now()).count(), 0, 5)));
    resend_frame_if_missed();
    check_liveness();
    check_frame_timeouts();
    const AskedFrame& f = asked_.at(id);
    bool all_answered = true;
    for (const auto& n : nodes_) {
      if (!n.live || f.asked.count(n.id) == 0) continue;
      const bool done = f.done.count(n.id) != 0;
      auto& listed = pending_->outcome.done;
      if (done && std::find(listed.begin(), listed.end(), n.id) == listed.end()) {
        listed.push_back(n.id);
        pending_->last_done = Clock::now();
      }
      all_answered = all_answered && (done || f.failed.count(n.id) != 0);
    }
    if (all_answered) break;
    if (Clock::now() >= deadline) return std::nullopt;
  }
  PendingFrame p = std::move(*pending_);
  pending_.reset();
  FrameOutcome out = std::move(p.outcome);
  const AskedFrame& f = asked_.at(id);
  for (const auto& node : f.asked) {
    const bool answered = f.done.count(node) != 0 || f.failed.count(node) != 0;
    if (!answered) out.lost.push_back(node);
  }
  out.lock_ms = ms_between(p.published, p.last_done);
  for (const auto& [node, ms] : frame_ms_) out.slowest_node_ms = std::max(out.slowest_node_ms, ms);
  out.lock_overhead_ms = std::max(0.0, out.lock_ms - out.slowest_node_ms);
  forget_old_frames();
  return out;
}

void WallSession::forget_old_frames() {
  // Complete frames go at once; the others after kFrameWindow frames, their
  // missing records then counted as expired.
  for (auto it = asked_.begin(); it != asked_.end();) {
    const bool pending = pending_ && pending_->outcome.frame_id == it->first;
    const bool too_old = it->first + kFrameWindow < next_frame_;
    if (!pending && (it->second.complete() || too_old)) {
      records_expired_ += it->second.done.size() - it->second.recorded.size();
      it = asked_.erase(it);
    } else {
      ++it;
    }
  }
}

FrameOutcome WallSession::run_frame(protocol::ImageRequest want_image, std::uint32_t preview_width) {
  request_frame(want_image, preview_width);
  while (true) {
    if (auto out = poll_frame(milliseconds(100))) return *out;
  }
}

void WallSession::resend_frame_if_missed() {
  // Two cases, each judged by the node's heartbeats two periods after the
  // request: neither rendering the frame nor done with it (the request never
  // reached it: a reconnecting SUB misses what was sent meanwhile), or done
  // with it while its answer never came (lost on a connection that went bad;
  // the daemon sends the same answer again).
  const milliseconds period(wall_.timeouts.heartbeat_ms);
  const auto now = Clock::now();
  const auto published = pending_->published;
  if (now - published < 2 * period) return;
  const std::uint64_t frame_id = pending_->outcome.frame_id;
  const AskedFrame& f = asked_.at(frame_id);
  for (auto& n : nodes_) {
    if (!n.live || f.asked.count(n.id) == 0 || f.done.count(n.id) != 0 || f.failed.count(n.id) != 0 ||
        n.rendering == frame_id || n.loading) {
      continue;
    }
    if (now - n.last_resend < 2 * period || n.last_seen < published + period) continue;
    // Not done and not yet past the request in its queue: busy with what came
    // before it (a reference, a command), so the request is not lost.
    if (n.heartbeat_frame < frame_id && n.heard_seq < pending_->published_seq) continue;
    const std::string why =
        n.heartbeat_frame >= frame_id
            ? "its heartbeat says it is done, but its answer never arrived"
            : "its heartbeats " + std::to_string(static_cast<long>(ms_between(published, now))) +
                  " ms after the request still report " + frame_text(n.heartbeat_frame) + " and no work";
    if (n.last_resend < published) log(n.id, "re-sending " + frame_text(frame_id) + ": " + why);
    n.last_resend = now;
    publish(n.id, *f.state);
    publish(n.id, protocol::Frame{session_id_, frame_id, f.state->state_seq, f.want_image, f.preview_width, f.refine});
  }
}

std::vector<std::pair<std::string, std::uint64_t>> WallSession::drain_records(std::uint64_t up_to_frame,
                                                                             milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  std::vector<std::pair<std::string, std::uint64_t>> missing;
  while (true) {
    missing.clear();
    // Every frame a node reported done must have its record; one of a node
    // that had a message refused since its frame_done may have been that
    // message: waiting would only cost the timeout.
    bool worth_waiting = false;
    for (const auto& [id, f] : asked_) {
      if (id > up_to_frame) break;
      for (const auto& node : f.done) {
        if (f.recorded.count(node) != 0) continue;
        missing.emplace_back(node, id);
        const NodeState* n = find(node);
        const auto done = f.done_at.find(node);
        if (n == nullptr || done == f.done_at.end() || n->last_refused < done->second) worth_waiting = true;
      }
    }
    if (missing.empty() || !worth_waiting || Clock::now() >= deadline) return missing;
    poll(milliseconds(10));
  }
}

}  // namespace voltune
