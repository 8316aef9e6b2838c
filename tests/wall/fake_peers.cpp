#include "tests/wall/fake_peers.hpp"

#include <thread>

#include <zmq_addon.hpp>

namespace voltune::test {

namespace {
using Clock = std::chrono::steady_clock;
}

FakeNode::FakeNode(const WallConfig& wall, const std::string& subscribe_as)
    : records_(ctx_, zmq::socket_type::dealer), events_(ctx_, zmq::socket_type::sub) {
  records_.set(zmq::sockopt::linger, 0);
  records_.set(zmq::sockopt::sndhwm, 100000);
  records_.connect(head_record_bind_endpoint(wall));
  if (!subscribe_as.empty()) {
    events_.set(zmq::sockopt::subscribe, std::string(protocol::kTopicAll));
    events_.set(zmq::sockopt::subscribe, subscribe_as);
    events_.connect(head_event_bind_endpoint(wall));
    subscribed_ = true;
  }
}

void FakeNode::send(const protocol::AnyMessage& body) { send_raw(protocol::encode({++seq_, body})); }

void FakeNode::send_raw(const std::string& bytes) { records_.send(zmq::buffer(bytes), zmq::send_flags::dontwait); }

std::vector<protocol::AnyMessage> FakeNode::receive() {
  std::vector<protocol::AnyMessage> out;
  while (subscribed_) {
    std::vector<zmq::message_t> parts;
    if (!zmq::recv_multipart(events_, std::back_inserter(parts), zmq::recv_flags::dontwait)) break;
    if (parts.size() != 2) continue;
    auto m = protocol::parse_message(parts[1].to_string_view(), "fake node", protocol::Channel::Events);
    if (m) out.push_back(m->body);
  }
  return out;
}

std::optional<std::string> FakeNode::join(WallSession& session, const std::string& id,
                                          std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    send(protocol::Hello{id, 4242, "fake device", protocol::kProtocolVersion, {}, protocol::new_token()});
    session.pump(std::chrono::milliseconds(50));
    for (const auto& w : of_type<protocol::Welcome>(receive())) {
      if (w.node != id) continue;
      send(protocol::Heartbeat{id, w.head_session, 0, 0});
      session.pump(std::chrono::milliseconds(50));
      return w.head_session;
    }
  }
  return std::nullopt;
}

FakeHead::FakeHead(const WallConfig& wall)
    : events_(ctx_, zmq::socket_type::pub), records_(ctx_, zmq::socket_type::router) {
  events_.set(zmq::sockopt::linger, 0);
  records_.set(zmq::sockopt::linger, 0);
  events_.bind(head_event_bind_endpoint(wall));
  records_.bind(head_record_bind_endpoint(wall));
}

void FakeHead::publish(const std::string& topic, const protocol::AnyMessage& body) {
  publish_raw(topic, protocol::encode({++seq_, body}));
}

void FakeHead::publish_raw(const std::string& topic, const std::string& bytes) {
  events_.send(zmq::buffer(topic), zmq::send_flags::sndmore);
  events_.send(zmq::buffer(bytes), zmq::send_flags::none);
}

std::vector<protocol::AnyMessage> FakeHead::receive(std::chrono::milliseconds wait) {
  std::vector<protocol::AnyMessage> out;
  zmq::pollitem_t items[] = {{static_cast<void*>(records_), 0, ZMQ_POLLIN, 0}};
  zmq::poll(items, 1, wait);
  while (true) {
    std::vector<zmq::message_t> parts;
    if (!zmq::recv_multipart(records_, std::back_inserter(parts), zmq::recv_flags::dontwait)) break;
    if (parts.size() != 2) continue;
    auto m = protocol::parse_message(parts[1].to_string_view(), "fake head", protocol::Channel::Records);
    if (m) out.push_back(m->body);
  }
  return out;
}

}  // namespace voltune::test
