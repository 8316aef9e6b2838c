#pragma once
// Empty-space skipping over a coarse grid: the volume is cut into bricks of
// kBrickSize^3 voxels; each brick keeps the range of normalised values that a
// trilinear sample inside it can take (its voxels plus a one-voxel margin, so
// float rounding at a brick face never reaches an unclassified voxel). A
// transfer function then marks a brick empty when no value in that range has
// opacity > 0, and the ray caster jumps over empty bricks without sampling.
// Exact by construction: only samples whose opacity is 0 are skipped.
#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec4.hpp>

#include "common/volume.hpp"

namespace voltune {

inline constexpr std::uint32_t kBrickSize = 4;  // 4 measured 1-4 % faster than 8 (docs/performance.md)

struct BrickRanges {
  std::array<std::uint32_t, 3> bricks{0, 0, 0};  // bricks per axis
  std::vector<float> min, max;                   // normalised [0, 1], one pair per brick, x fastest

  std::size_t count() const { return min.size(); }
};

// Per-brick value ranges of `volume` after the map the GPU applies
// (normalised = clamp(stored * scale + bias)). `normalised_floats`: for
// Float32 volumes, the texels as uploaded (already normalised); ignored else.
BrickRanges compute_brick_ranges(const Volume& volume, const std::vector<float>& normalised_floats);

// 1 for bricks that may hold opacity > 0 under the baked transfer-function
// table (`table[i]` = TF at i / (n - 1), linearly filtered between entries).
std::vector<std::uint32_t> classify_bricks(const BrickRanges& ranges, const std::vector<glm::vec4>& table);

// For each brick: 0 when occupied, else the Chebyshev distance (in bricks)
// to the nearest occupied brick, kNoOccupiedBrick when there is none. A ray
// in a brick at distance r can leap out of the cube of bricks within r - 1 of
// it without sampling.
inline constexpr std::uint32_t kNoOccupiedBrick = 1u << 20;
std::vector<std::uint32_t> brick_distances(const std::vector<std::uint32_t>& occupied,
                                           const std::array<std::uint32_t, 3>& bricks);

}  // namespace voltune
