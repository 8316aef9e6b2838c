#pragma once
// Refinement at rest (issue 15.3): while the camera and parameters stay, the
// wall renders the reference params on one lattice of a stride x stride
// interleave of 4 x 4 pixel blocks per frame, into the tile it showed last.
// Blocks, not single pixels: a SIMD group of 4 x 2 rays stays within one
// block, so a pass's rays are as coherent as the reference's (single-pixel
// lattices cost 2.7x the reference's time per ray on lavapipe, measured). After stride^2
// passes every pixel has its reference ray: the tile equals the reference
// image, at about the cost of rendering it once, and no pass costs more than
// 1/stride^2 of it. The lattices go in an order that spreads each pass's
// pixels over the holes the earlier ones left (farthest point first on the
// torus of offsets), so the partial images refine evenly.
#include <cstdint>
#include <utility>

#include "common/camera.hpp"

namespace voltune {

struct LatticeOffset {
  std::uint32_t x = 0, y = 0;  // block offset of the pass's lattice, 0 .. stride - 1
  bool operator==(const LatticeOffset&) const = default;
};

// Pixels per side of a lattice block (kRefineBlock in the shaders).
inline constexpr std::uint32_t kRefineBlock = 4;

// The wall pixel (one axis) of a pass's sample k, and whether wall pixel p
// belongs to the lattice with block offset o (shaders/raycast.comp and
// upscale.comp compute the same).
constexpr std::uint32_t lattice_pixel(std::uint32_t k, std::uint32_t stride, std::uint32_t o) {
  return ((k / kRefineBlock) * stride + o) * kRefineBlock + k % kRefineBlock;
}
constexpr bool on_lattice(std::uint32_t p, std::uint32_t stride, std::uint32_t o) {
  return (p / kRefineBlock) % stride == o;
}

// The lattice of pass `pass` (0 .. stride^2 - 1) of a stride (1 .. 8)
// interleave; pass 0 is (0, 0). Every offset appears exactly once.
LatticeOffset refine_offset(std::uint32_t stride, std::uint32_t pass);

// The samples a pass renders for `view`'s tile: sample k is wall pixel
// lattice_pixel(k), and the tile's lattice pixels are exactly the grid's
// samples (no margin: nothing interpolates between them).
LowResGrid lattice_grid(const TileView& view, std::uint32_t stride, LatticeOffset offset);

}  // namespace voltune
