#pragma once
// Watches the TCP connections of one ZeroMQ socket (a socket monitor on an
// inproc pair): whether the socket is connected now, and whether a new
// connection is connected to itself. A connecting socket whose kernel-chosen
// source port equals the port it connects to (possible while nothing listens
// there and the port lies in the local port range) is connected to itself:
// ZeroMQ sees a valid peer and never reconnects.
#include <optional>
#include <set>
#include <string>

#include <zmq.hpp>

namespace voltune {

class ConnectionMonitor {
 public:
  // Starts monitoring `socket` (which must outlive this object or be
  // replaced only after it is destroyed); `name` makes the inproc address unique.
  ConnectionMonitor(zmq::context_t& context, zmq::socket_t& socket, const std::string& name);
  ~ConnectionMonitor();
  ConnectionMonitor(const ConnectionMonitor&) = delete;
  ConnectionMonitor& operator=(const ConnectionMonitor&) = delete;

  // Poll this for ZMQ_POLLIN, then call drain().
  zmq::socket_t& events() { return pair_; }
  // Reads the queued events; returns "local A = remote A" for a connection
  // that is connected to itself, if one came up.
  std::optional<std::string> drain();
  bool connected() const { return !open_.empty(); }

 private:
  zmq::socket_t* watched_;
  zmq::socket_t pair_;
  std::set<int> open_;  // file descriptors of the live connections
};

// "127.0.0.1:5561" for both ends of a connected TCP socket when they are the
// same address and port; nothing otherwise.
std::optional<std::string> self_connection(int fd);

}  // namespace voltune
