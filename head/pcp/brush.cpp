#include "head/pcp/brush.hpp"

#include <algorithm>
#include <cmath>

namespace voltune::pcp {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMax = std::numeric_limits<double>::max();
constexpr double kHalfBand = AxisBands::kGap / 2;
}  // namespace

bool brush_contains(const Brush& b, double v) {
  if (std::isnan(v)) return b.include_missing;
  if (std::isinf(v) && b.include_infinite) return true;
  return b.lo <= v && v <= b.hi;
}

bool any_brush_contains(std::span<const Brush> brushes, double value) {
  return std::any_of(brushes.begin(), brushes.end(), [&](const Brush& b) { return brush_contains(b, value); });
}

Brush brush_from_normalised(const AxisSettings& s, const AxisRange& r, double t0, double t1) {
  const double ta = std::min(t0, t1), tb = std::max(t0, t1);
  const bool inv = s.inverted;
  auto covers = [&](double centre) { return ta <= centre + kHalfBand && tb >= centre - kHalfBand; };
  const bool missing = covers(AxisBands::missing_t());
  const bool neg_inf = covers(AxisBands::neg_infinite_t(inv));
  const bool below = covers(AxisBands::below_t(inv));
  const bool above = covers(AxisBands::above_t(inv));
  const bool pos_inf = covers(AxisBands::pos_infinite_t(inv));
  const double a = std::max(ta, 0.0), b = std::min(tb, 1.0);
  const bool inside = a <= b;
  double in_lo = 0.0, in_hi = 0.0;
  if (inside) {
    const double va = axis_value_at(s, r, a), vb = axis_value_at(s, r, b);
    in_lo = std::min(va, vb);
    in_hi = std::max(va, vb);
  }
  // In data order the covered parts are contiguous: -inf, below, inside, above, +inf.
  Brush brush;
  brush.include_missing = missing;
  brush.lo = neg_inf ? -kInf : below ? -kMax : inside ? in_lo : above ? r.max : pos_inf ? kInf : kInf;
  brush.hi = pos_inf ? kInf : above ? kMax : inside ? in_hi : below ? r.min : neg_inf ? -kInf : -kInf;
  return brush;
}

std::optional<BrushSpan> brush_span(const AxisSettings& s, const AxisRange& r, const Brush& brush) {
  if (!(brush.lo <= brush.hi)) return std::nullopt;
  // A bound in a band covers that band up to its far side.
  auto extent = [&](double v, bool upper) {
    const AxisPosition p = axis_position(s, r, v);
    if (p.kind == AxisPosition::Inside) return p.t;
    const bool towards_top = upper != s.inverted;
    return p.t + (towards_top ? kHalfBand : -kHalfBand);
  };
  const double lo_t = extent(brush.lo, false), hi_t = extent(brush.hi, true);
  return BrushSpan{std::min(lo_t, hi_t), std::max(lo_t, hi_t)};
}

}  // namespace voltune::pcp
