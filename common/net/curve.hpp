#pragma once
// ZeroMQ CURVE for the wall (the one non-pure part of common/, in its own
// library voltune_net): key pairs, secret-key files, server and client
// socket setup, and a ZAP handler that admits only the wall's node keys and
// names each connection after its node (messages then carry that name as
// their "User-Id", so a node cannot speak for another).
#include <atomic>
#include <map>
#include <string>
#include <mutex>
#include <thread>
#include <utility>

#include <zmq.hpp>

#include "common/result.hpp"
#include "common/wall_config.hpp"

namespace voltune::net {

bool curve_available();
// {public, secret}, both Z85.
std::pair<std::string, std::string> generate_keypair();
// A Z85 secret key from a file (40 characters; surrounding whitespace ignored).
Result<std::string> read_secret_key(const std::string& path);
// Writes a secret key to `path` readable by the owner only.
Status write_secret_key(const std::string& path, const std::string& secret);

// The head's sockets: CURVE servers with the head's secret key.
Status make_curve_server(zmq::socket_t& socket, const CurveKeys& head);
// A daemon's sockets: CURVE clients that only talk to `server_public`.
Status make_curve_client(zmq::socket_t& socket, const CurveKeys& own, const std::string& server_public);

// Answers ZAP requests on inproc://zeromq.zap.01 of `context` from its own
// thread: a CURVE client whose public key is in `allowed` (Z85 key -> user
// id) is admitted as that user, any other is refused. Create it before the
// sockets it guards bind.
class ZapHandler {
 public:
  ZapHandler(zmq::context_t& context, std::map<std::string, std::string> allowed);
  ~ZapHandler();
  ZapHandler(const ZapHandler&) = delete;
  ZapHandler& operator=(const ZapHandler&) = delete;
  std::uint64_t refused() const { return refused_.load(); }
  // "from 127.0.0.1 with key rX3c…" of the last refused handshake ("" before any).
  std::string last_refusal() const;

 private:
  void serve();
  zmq::socket_t socket_;
  std::map<std::string, std::string> allowed_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> refused_{0};
  mutable std::mutex last_mutex_;
  std::string last_refusal_;
  std::thread thread_;
};

}  // namespace voltune::net
