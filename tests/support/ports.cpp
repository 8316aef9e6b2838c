#include "tests/support/ports.hpp"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <random>
#include <stdexcept>

#include "common/wall_config.hpp"

namespace voltune::test {

std::vector<std::uint16_t> free_ports(std::size_t count) {
  const auto range = local_port_range().value_or(std::pair<std::uint16_t, std::uint16_t>{32768, 60999});
  std::vector<std::uint16_t> candidates;
  if (range.first > 11000) {
    for (std::uint32_t p = 10000; p < range.first; ++p) candidates.push_back(static_cast<std::uint16_t>(p));
  } else {
    for (std::uint32_t p = range.second + 1u; p < 65536; ++p) candidates.push_back(static_cast<std::uint16_t>(p));
  }
  std::shuffle(candidates.begin(), candidates.end(), std::mt19937(std::random_device{}()));
  std::vector<std::uint16_t> ports;
  std::vector<int> held;  // kept bound until all are found: no port twice
  for (std::uint16_t p : candidates) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(p);
    if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
      close(fd);
      continue;
    }
    held.push_back(fd);
    ports.push_back(p);
    if (ports.size() == count) break;
  }
  for (int fd : held) close(fd);
  if (ports.size() < count) throw std::runtime_error("free_ports: not enough free ports outside the local range");
  return ports;
}

}  // namespace voltune::test
