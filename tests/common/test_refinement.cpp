// The lattices of refinement at rest (common/refinement.hpp): every offset
// once, spread out, and the samples of a pass exactly the tile's pixels in
// the lattice's 4 x 4 blocks; the whole wall's lattices cover every pixel once.
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>
#include <vector>

#include "common/refinement.hpp"

using namespace voltune;

TEST_CASE("Refinement passes visit every lattice offset once, spread out", "[common.refine]") {
  for (std::uint32_t s = 1; s <= 8; ++s) {
    std::set<std::pair<std::uint32_t, std::uint32_t>> seen;
    for (std::uint32_t k = 0; k < s * s; ++k) {
      const LatticeOffset o = refine_offset(s, k);
      CHECK(o.x < s);
      CHECK(o.y < s);
      seen.insert({o.x, o.y});
    }
    CHECK(seen.size() == s * s);
    CHECK(refine_offset(s, 0) == LatticeOffset{0, 0});
    if (s >= 2) {
      // The second pass lies as far from the first as the torus allows.
      const LatticeOffset o = refine_offset(s, 1);
      const auto wrap = [s](std::uint32_t a) { return std::min(a, s - a); };
      CHECK(wrap(o.x) == s / 2);
      CHECK(wrap(o.y) == s / 2);
    }
  }
  CHECK_THROWS(refine_offset(3, 9));
  CHECK_THROWS(refine_offset(0, 0));
  CHECK_THROWS(refine_offset(9, 0));
}

TEST_CASE("A pass's samples are exactly the tile's lattice pixels", "[common.refine]") {
  for (std::uint32_t s = 1; s <= 8; ++s) {
    for (const PixelRect tile : {PixelRect{0, 0, 23, 17}, PixelRect{5, 3, 1, 9}, PixelRect{11, 7, 12, 10},
                                 PixelRect{30, 20, 9, 6}}) {
      TileView view;
      view.wall_width = 39;
      view.wall_height = 26;
      view.tile = tile;
      for (std::uint32_t k = 0; k < s * s; ++k) {
        const LatticeOffset o = refine_offset(s, k);
        const LowResGrid g = lattice_grid(view, s, o);
        std::set<std::pair<std::uint32_t, std::uint32_t>> expected, got;
        for (std::uint32_t y = tile.y; y < tile.y + tile.height; ++y) {
          for (std::uint32_t x = tile.x; x < tile.x + tile.width; ++x) {
            if (on_lattice(x, s, o.x) && on_lattice(y, s, o.y)) expected.insert({x, y});
          }
        }
        for (std::uint32_t j = 0; j < g.height; ++j) {
          for (std::uint32_t i = 0; i < g.width; ++i) {
            got.insert({lattice_pixel(g.origin_x + i, s, o.x), lattice_pixel(g.origin_y + j, s, o.y)});
          }
        }
        INFO("stride " << s << " offset " << o.x << "," << o.y << " tile " << tile.x << "," << tile.y);
        CHECK(got == expected);
        CHECK(g.origin_x + g.width <= g.grid_width);
        CHECK(g.origin_y + g.height <= g.grid_height);
      }
    }
  }
}

TEST_CASE("The lattices of one stride cover every pixel of the wall once", "[common.refine]") {
  for (std::uint32_t s = 1; s <= 8; ++s) {
    for (const std::uint32_t wall : {1u, 3u, 4u, 37u, 64u, 1080u}) {
      std::vector<int> covered(wall, 0);
      for (std::uint32_t o = 0; o < s; ++o) {
        for (std::uint32_t p = 0; p < wall; ++p) covered[p] += on_lattice(p, s, o);
      }
      INFO("stride " << s << " wall " << wall);
      CHECK(std::all_of(covered.begin(), covered.end(), [](int c) { return c == 1; }));
    }
  }
  // Samples map to increasing pixels, each on its own lattice.
  for (std::uint32_t k = 0; k + 1 < 100; ++k) {
    CHECK(lattice_pixel(k + 1, 3, 2) > lattice_pixel(k, 3, 2));
    CHECK(on_lattice(lattice_pixel(k, 3, 2), 3, 2));
  }
}
