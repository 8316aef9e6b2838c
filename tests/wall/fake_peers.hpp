#pragma once
// Programs that speak the wall protocol without being what they claim: a
// node impostor (its own connection to a head's sockets) and a head
// impostor (a program holding the head's ports while no head runs). The
// tests use them to check what the head and the daemons refuse.
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "common/protocol.hpp"
#include "common/wall_config.hpp"
#include "head/wall/session.hpp"

namespace voltune::test {

// Connects to the head's records socket (DEALER, like a daemon) and, when
// `subscribe_as` is given, to its events socket with that node's topics.
class FakeNode {
 public:
  explicit FakeNode(const WallConfig& wall, const std::string& subscribe_as = "");
  void send(const protocol::AnyMessage& body);
  void send_raw(const std::string& bytes);
  // Events received so far (parsed; what does not parse is dropped).
  std::vector<protocol::AnyMessage> receive();
  // Says hello as `id` until the session welcomes it (pumping `session`),
  // then a heartbeat naming the session. The session id, or nothing.
  std::optional<std::string> join(WallSession& session, const std::string& id,
                                  std::chrono::milliseconds timeout = std::chrono::milliseconds(10'000));

 private:
  zmq::context_t ctx_{1};
  zmq::socket_t records_, events_;
  bool subscribed_ = false;
  std::uint64_t seq_ = 0;
};

// Binds the head's two ports of `wall` (PUB and ROUTER, no CURVE).
class FakeHead {
 public:
  explicit FakeHead(const WallConfig& wall);
  void publish(const std::string& topic, const protocol::AnyMessage& body);
  void publish_raw(const std::string& topic, const std::string& bytes);
  // What the daemons sent (parsed), waiting up to `wait` for the first.
  std::vector<protocol::AnyMessage> receive(std::chrono::milliseconds wait = std::chrono::milliseconds(0));

 private:
  zmq::context_t ctx_{1};
  zmq::socket_t events_, records_;
  std::uint64_t seq_ = 0;
};

template <class T>
std::vector<T> of_type(const std::vector<protocol::AnyMessage>& ms) {
  std::vector<T> out;
  for (const auto& m : ms) {
    if (const T* t = std::get_if<T>(&m)) out.push_back(*t);
  }
  return out;
}

}  // namespace voltune::test
