#pragma once
// Free loopback ports for tests, outside the kernel's local port range (a
// port from bind(0) lies inside it, where a daemon may connect to itself:
// docs/wall.md, "Ports"). Picked at random and checked by binding.
#include <cstdint>
#include <vector>

namespace voltune::test {

std::vector<std::uint16_t> free_ports(std::size_t count);

}  // namespace voltune::test
