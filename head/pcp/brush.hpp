#pragma once
// Brushes of the parallel-coordinates plot: ranges in data units on an axis.
// Ranges on one axis OR, axes AND (the model combines them). The outlier
// bands can be brushed: [x, +inf] holds +inf (PSNR of identical tiles), and
// the flags take the infinite or missing band explicitly.
#include <limits>
#include <span>

#include "head/pcp/axes.hpp"

namespace voltune::pcp {

struct Brush {
  // Inclusive, lo <= value <= hi, so an infinite bound holds that infinity.
  // lo > hi holds no finite value (a brush of the flags alone).
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool include_infinite = false;  // +inf and -inf, whatever lo and hi are
  bool include_missing = false;   // NaN / absent values
  bool operator==(const Brush&) const = default;
};

// Whether `value` (NaN = missing) is in the brush.
bool brush_contains(const Brush& brush, double value);
// Whether any of the brushes holds `value` (false for none).
bool any_brush_contains(std::span<const Brush> brushes, double value);

// The brush covering axis positions [t0, t1] (either order; the GUI drags in
// screen space), through the axis' range, scale and inversion. Positions
// outside [0, 1] reach into the bands (AxisBands): covering a band takes in
// all it holds, e.g. the top band of a non-inverted axis gives hi = +inf,
// the Missing band sets include_missing.
Brush brush_from_normalised(const AxisSettings& settings, const AxisRange& range, double t0, double t1);

// The axis positions [t_lo, t_hi] that [lo, hi] of a brush covers (for
// drawing it), a bound in a band reaching to the band's far side; nullopt when
// lo > hi. The flags are not spans: the view marks those bands itself.
struct BrushSpan {
  double t_lo = 0.0, t_hi = 0.0;
};
std::optional<BrushSpan> brush_span(const AxisSettings& settings, const AxisRange& range, const Brush& brush);

}  // namespace voltune::pcp
