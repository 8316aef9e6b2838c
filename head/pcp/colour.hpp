#pragma once
// Colours of the parallel-coordinates lines, shared with the wall preview so
// a node's tile overlay and its lines match: by node (a fixed qualitative
// palette) or chronological (a sequential ramp, old = dark blue, new = yellow,
// luminance rising monotonically so it survives a grey-scale projector).
#include <cstddef>
#include <span>

namespace voltune::pcp {

struct Rgba {
  float r = 0.0f, g = 0.0f, b = 0.0f, a = 1.0f;
  bool operator==(const Rgba&) const = default;
};

// Tableau 10: ten colours that stay apart on a dark picture.
std::span<const Rgba> node_palette();
// palette[node_index % palette size].
Rgba node_colour(std::size_t node_index);
// Lines of the whole wall (global aggregation) when colouring by node.
inline constexpr Rgba kWallColour{0.92f, 0.92f, 0.92f, 1.0f};
// Refinement passes at rest, in either colour mode: a faint slate under the
// user's frames, so the setting the user chose stays the line that stands out.
inline constexpr Rgba kRefinementColour{0.50f, 0.56f, 0.66f, 0.40f};

// s in [0, 1]: 0 = oldest (dark blue) ... 1 = newest (yellow); clamped.
Rgba chronological_colour(double s);

// Rec. 709 luma of the colour (used to check the ramp is monotone).
float luma(const Rgba& c);

}  // namespace voltune::pcp
