#pragma once
// Pre-integrated transfer functions (Engel, Kraus, Ertl 2001): the colour and
// opacity of a whole ray segment along which the normalised value runs
// linearly from `front` to `back`, integrated finely instead of sampled once.
// The ray caster looks segments up in a size x size table built here; the
// oracle uses the same integral in float64 with many more sub-steps.
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "common/transfer_function.hpp"

namespace voltune {

// The integral of one segment of `length` reference steps (voxels of the
// smallest spacing; the TF's alpha is the opacity of one), front to back
// over `substeps` equal parts, each with the TF at its middle value and
// alpha 1 - (1 - a)^(length / substeps), a capped at 1 - 1e-9 (so a TF that
// touches 1 at one value has the finite integral it has in the limit). Returns the segment's opacity in
// .a and its colour as the opacity-weighted mean (C / A; the TF's colour at
// the middle value when A is 0), so a caller composites it like one sample.
glm::dvec4 preintegrate_segment(const std::function<glm::dvec4(double)>& tf, double front, double back,
                                double length, std::uint32_t substeps);

struct PreintegrationTable {
  std::uint32_t size = 0;   // entries per axis; entry i at value i / (size - 1)
  double length = 0.0;      // segment length in reference steps (sampleDist)
  // texels[back * size + front]: RGBA as preintegrate_segment gives it, alpha
  // never rounded to 0 where the double is > 0 (emptiness decides skipping).
  std::vector<glm::vec4> texels;
  double build_ms = 0.0;
};

// Sub-steps: 16 cells of value per table step (1/4080 of the value range),
// the TF at each cell's middle, composited for all entries of one segment
// length at once (O(size x cells) in all, not O(size^2 x cells)): a few ms.
// threads 0: one per core.
PreintegrationTable build_preintegration_table(const TransferFunction& tf, double length, std::uint32_t size = 256,
                                               unsigned threads = 0);

}  // namespace voltune
