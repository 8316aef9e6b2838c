#include "head/gui/synthetic_wall.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "common/image.hpp"
#include "common/protocol.hpp"

namespace voltune::gui {

namespace {

using Clock = std::chrono::steady_clock;

Result<std::uint16_t> free_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return make_error("synthetic wall: no socket for a free port");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof(addr);
  const bool ok = bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 &&
                  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0;
  close(fd);
  if (!ok) return make_error("synthetic wall: no free loopback port");
  return ntohs(addr.sin_port);
}

// One simulated node's connection and what it is doing.
struct Node {
  std::size_t index = 0;
  std::string id;
  std::unique_ptr<zmq::socket_t> records;
  std::uint64_t seq = 0;
  bool welcomed = false;
  std::uint64_t state_seq = 0, last_frame = 0;
  Clock::time_point last_sent{};
  void send(const protocol::AnyMessage& body) {
    last_sent = Clock::now();
    const std::string bytes = protocol::encode({++seq, body});
    (void)records->send(zmq::buffer(bytes), zmq::send_flags::dontwait);
  }
};

// A frame a node has rendered and will report at `due`.
struct Pending {
  Clock::time_point due;
  std::size_t node = 0;
  protocol::Frame frame;
  MetricRecord record;
};

ImageRGBA8 tile_picture(std::uint32_t w, std::uint32_t h, double coverage) {
  ImageRGBA8 img(w, h);
  const auto level = static_cast<std::uint8_t>(std::lround(40.0 + 120.0 * coverage));
  for (std::size_t i = 0; i < img.pixels.size(); i += 4) {
    img.pixels[i] = static_cast<std::uint8_t>(level / 2);
    img.pixels[i + 1] = static_cast<std::uint8_t>(level * 3 / 4);
    img.pixels[i + 2] = level;
    img.pixels[i + 3] = 255;
  }
  return img;
}

}  // namespace

Result<WallConfig> synthetic_wall_config(const pcp::SyntheticSpec& spec) {
  if (spec.nodes < 1 || spec.nodes > pcp::kMaxSyntheticNodes) {
    return make_error("--synthetic: " + std::to_string(spec.nodes) + " nodes, expected 1.." +
                      std::to_string(pcp::kMaxSyntheticNodes));
  }
  const pcp::SyntheticLayout layout = pcp::synthetic_layout(spec);
  WallConfig w;
  w.name = "synthetic-" + std::to_string(spec.nodes);
  w.description = "simulated nodes inside the head (voltune-head gui --synthetic)";
  w.wall_width = layout.wall_width;
  w.wall_height = layout.wall_height;
  w.head.host = w.head.bind = "127.0.0.1";
  auto events = free_port();
  if (!events) return events.error();
  auto records = free_port();
  while (records && *records == *events) records = free_port();
  if (!records) return records.error();
  w.head.event_port = *events;
  w.head.record_port = *records;
  w.timeouts.node_lost_ms = 10'000;
  w.timeouts.heartbeat_ms = 250;
  for (std::size_t i = 0; i < spec.nodes; ++i) {
    NodeConfig n;
    n.id = pcp::synthetic_node_id(i);
    n.host = n.bind = "127.0.0.1";
    n.tile = layout.tiles[i];
    w.nodes.push_back(n);
  }
  if (auto s = validate(w, "synthetic wall"); !s) return s.error();
  return w;
}

SyntheticWall::SyntheticWall(const WallConfig& wall, const pcp::SyntheticSpec& spec) : wall_(wall), spec_(spec) {}

std::unique_ptr<SyntheticWall> SyntheticWall::start(const WallConfig& wall, const pcp::SyntheticSpec& spec) {
  std::unique_ptr<SyntheticWall> w(new SyntheticWall(wall, spec));
  w->thread_ = std::thread([p = w.get()] { p->run(); });
  return w;
}

SyntheticWall::~SyntheticWall() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void SyntheticWall::run() {
  zmq::context_t ctx(1);
  zmq::socket_t events(ctx, zmq::socket_type::sub);
  events.set(zmq::sockopt::linger, 0);
  events.set(zmq::sockopt::subscribe, "");  // every node's topics; filtered below
  events.connect(node_event_connect_endpoint(wall_, 0));
  std::vector<Node> nodes(wall_.nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    nodes[i].index = i;
    nodes[i].id = wall_.nodes[i].id;
    nodes[i].records = std::make_unique<zmq::socket_t>(ctx, zmq::socket_type::dealer);
    nodes[i].records->set(zmq::sockopt::linger, 0);
    nodes[i].records->set(zmq::sockopt::sndhwm, 100000);
    nodes[i].records->connect(node_record_connect_endpoint(wall_, i));
  }
  const pcp::SyntheticLayout layout = pcp::synthetic_layout(spec_);
  std::string session;
  std::map<std::uint64_t, protocol::State> states;  // the session's latest few, by state_seq
  std::vector<Pending> pending;
  auto last_beat = Clock::now() - std::chrono::hours(1);
  const auto beat = std::chrono::milliseconds(wall_.timeouts.heartbeat_ms / 2);

  const auto take_frame = [&](Node& n, const protocol::Frame& f) {
    if (f.frame_id <= n.last_frame || f.head_session != session) return;
    const auto st = states.find(f.state_seq);
    if (st == states.end()) return;  // the head re-sends state and frame when we report the older one
    n.last_frame = f.frame_id;
    n.state_seq = f.state_seq;
    pcp::SyntheticScene scene{st->second.volume, st->second.transfer_function.name, st->second.camera,
                              st->second.params};
    Pending p{Clock::now(), n.index, f, pcp::synthetic_record(spec_, layout, n.index, f.frame_id, scene)};
    p.due += std::chrono::microseconds(static_cast<long>(p.record.frame_ms * 1000.0));
    pending.push_back(std::move(p));
  };

  while (!stop_) {
    // What the head published.
    zmq::pollitem_t items[] = {{static_cast<void*>(events), 0, ZMQ_POLLIN, 0}};
    zmq::poll(items, 1, std::chrono::milliseconds(2));
    for (int budget = 0; budget < 1000; ++budget) {
      std::vector<zmq::message_t> parts;
      if (!zmq::recv_multipart(events, std::back_inserter(parts), zmq::recv_flags::dontwait)) break;
      if (parts.size() != 2) continue;
      const std::string topic = parts[0].to_string();
      auto m = protocol::parse_message(parts[1].to_string_view(), "synthetic wall", protocol::Channel::Events);
      if (!m) continue;
      if (const auto* w = std::get_if<protocol::Welcome>(&m->body)) {
        for (Node& n : nodes) {
          if (n.id != w->node) continue;
          if (session != w->head_session) {
            session = w->head_session;
            states.clear();
          }
          n.welcomed = true;
          n.send(protocol::Heartbeat{n.id, session, n.state_seq, n.last_frame});
        }
      } else if (const auto* s = std::get_if<protocol::State>(&m->body)) {
        if (s->head_session != session) continue;
        states[s->state_seq] = *s;
        while (states.size() > 8) states.erase(states.begin());
        // Applied at once (nothing to load), so heartbeats do not ask for it again.
        for (Node& n : nodes) n.state_seq = std::max(n.state_seq, s->state_seq);
      } else if (const auto* f = std::get_if<protocol::Frame>(&m->body)) {
        for (Node& n : nodes) {
          if (n.welcomed && protocol::topic_addresses(topic, n.id)) take_frame(n, *f);
        }
      }
    }
    // Frames whose time has come.
    const auto now = Clock::now();
    for (auto it = pending.begin(); it != pending.end();) {
      if (it->due > now) {
        ++it;
        continue;
      }
      Node& n = nodes[it->node];
      const protocol::Frame& f = it->frame;
      n.send(protocol::FrameDone{n.id, session, f.frame_id, f.state_seq, it->record.frame_ms});
      n.send(protocol::Record{n.id, session, f.frame_id, it->record});
      if (f.want_image == protocol::ImageRequest::Preview) {
        const PixelRect& t = wall_.nodes[n.index].tile;
        const double s = static_cast<double>(f.preview_width) / wall_.wall_width;
        const auto w = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::lround(t.width * s)));
        const auto h = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::lround(t.height * s)));
        protocol::TileImage tile;
        tile.node = n.id;
        tile.head_session = session;
        tile.frame_id = f.frame_id;
        tile.width = w;
        tile.height = h;
        tile.encoding = protocol::ImageEncoding::Rgba8Base64;
        tile.data = tile_picture(w, h, pcp::synthetic_coverage(layout, n.index)).pixels;
        n.send(tile);
      }
      ++frames_answered_;
      it = pending.erase(it);
    }
    // Hello until welcomed, heartbeats after from a node that has been quiet
    // (what a daemon does: the head takes any message as a sign of life).
    if (now - last_beat >= beat) {
      last_beat = now;
      for (Node& n : nodes) {
        if (n.welcomed && now - n.last_sent < beat) continue;
        if (!n.welcomed) {
          n.send(protocol::Hello{n.id, static_cast<std::int64_t>(getpid()), "synthetic GPU", protocol::kProtocolVersion, {}, protocol::new_token()});
        } else {
          n.send(protocol::Heartbeat{n.id, session, n.state_seq, n.last_frame});
        }
      }
    }
  }
}

}  // namespace voltune::gui
