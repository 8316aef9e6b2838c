#pragma once
// A loopback TCP proxy for tests: listens on one port and forwards every
// connection to another, byte for byte both ways, until told to drop: then
// it keeps the connections open but forwards nothing (what a stale peer or
// a firewall that drops packets looks like to both ends).
#include <atomic>
#include <cstdint>
#include <thread>

namespace voltune::test {

class TcpProxy {
 public:
  TcpProxy(std::uint16_t listen_port, std::uint16_t target_port);
  ~TcpProxy();
  TcpProxy(const TcpProxy&) = delete;
  TcpProxy& operator=(const TcpProxy&) = delete;

  void set_dropping(bool drop) { dropping_ = drop; }
  std::uint64_t connections() const { return connections_; }
  std::uint64_t bytes_dropped() const { return dropped_; }

 private:
  void run();
  int listener_ = -1;
  std::uint16_t target_;
  std::atomic<bool> dropping_{false}, stop_{false};
  std::atomic<std::uint64_t> connections_{0}, dropped_{0};
  std::thread thread_;
};

}  // namespace voltune::test
