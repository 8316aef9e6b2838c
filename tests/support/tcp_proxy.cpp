#include "tests/support/tcp_proxy.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

namespace voltune::test {

namespace {

sockaddr_in loopback(std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  return a;
}

}  // namespace

TcpProxy::TcpProxy(std::uint16_t listen_port, std::uint16_t target_port) : target_(target_port) {
  listener_ = socket(AF_INET, SOCK_STREAM, 0);
  const int one = 1;
  setsockopt(listener_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  sockaddr_in a = loopback(listen_port);
  if (bind(listener_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0 || listen(listener_, 16) != 0) {
    close(listener_);
    throw std::runtime_error("TcpProxy: cannot listen on port " + std::to_string(listen_port));
  }
  thread_ = std::thread([this] { run(); });
}

TcpProxy::~TcpProxy() {
  stop_ = true;
  thread_.join();
  close(listener_);
}

void TcpProxy::run() {
  std::vector<std::pair<int, int>> pairs;  // (accepted, to target)
  char buf[65536];
  while (!stop_) {
    std::vector<pollfd> fds = {{listener_, POLLIN, 0}};
    for (const auto& [a, b] : pairs) {
      fds.push_back({a, POLLIN, 0});
      fds.push_back({b, POLLIN, 0});
    }
    if (poll(fds.data(), fds.size(), 50) <= 0) continue;
    if ((fds[0].revents & POLLIN) != 0) {
      const int a = accept(listener_, nullptr, nullptr);
      const int b = socket(AF_INET, SOCK_STREAM, 0);
      sockaddr_in t = loopback(target_);
      if (a >= 0 && connect(b, reinterpret_cast<sockaddr*>(&t), sizeof(t)) == 0) {
        pairs.emplace_back(a, b);
        ++connections_;
      } else {
        if (a >= 0) close(a);
        close(b);
      }
    }
    std::vector<std::pair<int, int>> kept;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      auto [a, b] = pairs[i];
      bool closed = false;
      for (const auto& [from, to, ev] : {std::tuple{a, b, fds[1 + 2 * i].revents}, std::tuple{b, a, fds[2 + 2 * i].revents}}) {
        if ((ev & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
        const ssize_t n = read(from, buf, sizeof(buf));
        if (n <= 0) {
          closed = true;
          break;
        }
        if (dropping_) dropped_ += static_cast<std::uint64_t>(n);
        else if (write(to, buf, static_cast<std::size_t>(n)) != n) closed = true;
      }
      if (closed) {
        close(a);
        close(b);
      } else {
        kept.emplace_back(a, b);
      }
    }
    pairs = std::move(kept);
  }
  for (const auto& [a, b] : pairs) {
    close(a);
    close(b);
  }
}

}  // namespace voltune::test
