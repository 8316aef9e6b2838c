#include "common/refinement.hpp"

#include <array>
#include <limits>
#include <stdexcept>
#include <vector>

#include "common/protocol.hpp"

namespace voltune {

namespace {

// Greedy farthest-point order of the stride x stride offsets on a torus
// (pixels wrap to the next lattice cell), ties broken by scan order.
std::vector<LatticeOffset> farthest_point_order(std::uint32_t s) {
  std::vector<LatticeOffset> order{{0, 0}};
  std::vector<bool> taken(std::size_t{s} * s, false);
  taken[0] = true;
  const auto wrap = [s](std::uint32_t a, std::uint32_t b) {
    const std::uint32_t d = a > b ? a - b : b - a;
    return std::min(d, s - d);
  };
  while (order.size() < std::size_t{s} * s) {
    std::uint32_t best = 0, best_d = 0;
    bool found = false;
    for (std::uint32_t i = 0; i < s * s; ++i) {
      if (taken[i]) continue;
      std::uint32_t nearest = std::numeric_limits<std::uint32_t>::max();
      for (const auto& o : order) {
        const std::uint32_t dx = wrap(i % s, o.x), dy = wrap(i / s, o.y);
        nearest = std::min(nearest, dx * dx + dy * dy);
      }
      if (!found || nearest > best_d) {
        best = i;
        best_d = nearest;
        found = true;
      }
    }
    taken[best] = true;
    order.push_back({best % s, best / s});
  }
  return order;
}

}  // namespace

LatticeOffset refine_offset(std::uint32_t stride, std::uint32_t pass) {
  if (stride < 1 || stride > protocol::kMaxRefineStride || pass >= stride * stride) {
    throw std::invalid_argument("refine_offset: pass " + std::to_string(pass) + " of stride " +
                                std::to_string(stride));
  }
  static const std::array<std::vector<LatticeOffset>, protocol::kMaxRefineStride + 1> orders = [] {
    std::array<std::vector<LatticeOffset>, protocol::kMaxRefineStride + 1> all;
    for (std::uint32_t s = 1; s <= protocol::kMaxRefineStride; ++s) all[s] = farthest_point_order(s);
    return all;
  }();
  return orders[stride][pass];
}

LowResGrid lattice_grid(const TileView& view, std::uint32_t stride, LatticeOffset offset) {
  // Samples are in pixel order, so the tile's lattice pixels are the samples
  // from the first whose pixel is in the tile to the last.
  const auto range = [stride](std::uint32_t first, std::uint32_t count, std::uint32_t o, std::uint32_t wall,
                              std::uint32_t& origin, std::uint32_t& size, std::uint32_t& grid) {
    // Samples of the whole wall: whole blocks before the last, and its pixels within the wall.
    const std::uint32_t blocks = (wall + kRefineBlock - 1) / kRefineBlock;  // blocks along the wall
    const std::uint32_t mine = blocks > o ? (blocks - o + stride - 1) / stride : 0;  // of this lattice
    grid = 0;
    if (mine > 0) {
      const std::uint32_t last_block_px = ((mine - 1) * stride + o) * kRefineBlock;
      grid = (mine - 1) * kRefineBlock + std::min(kRefineBlock, wall - last_block_px);
    }
    origin = 0;
    size = 0;
    bool found = false;
    for (std::uint32_t k = 0; k < grid; ++k) {
      const std::uint32_t p = lattice_pixel(k, stride, o);
      if (p < first) continue;
      if (p >= first + count) break;
      if (!found) origin = k;
      found = true;
      size = k - origin + 1;
    }
  };
  LowResGrid g;
  range(view.tile.x, view.tile.width, offset.x, view.wall_width, g.origin_x, g.width, g.grid_width);
  range(view.tile.y, view.tile.height, offset.y, view.wall_height, g.origin_y, g.height, g.grid_height);
  return g;
}

}  // namespace voltune
