#pragma once
// The axes of the parallel-coordinates plot: one table of definitions (which
// value of a metric record each axis shows), the per-axis settings the user
// changes (range, scale, inversion) and the mapping of a value to a position
// along an axis, outlier bands included. Pure: no drawing.
//
// Positions: t = 0 is the bottom end of the axis, t = 1 the top end. Values
// that cannot sit on the axis are never dropped; they go to bands beyond the
// ends (t outside [0, 1], see AxisBands):
//   top side (data-high end):    Above (finite, > max)   then Infinite (+inf)
//   bottom side (data-low end):  Below (finite, < min, or <= 0 on a log axis)
//                                then Infinite (-inf), then Missing (NaN or absent)
// Inverting an axis swaps the data-high and data-low sides; Missing stays
// at the very bottom.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/metric_record.hpp"
#include "common/render_params.hpp"
#include "common/result.hpp"

namespace voltune::pcp {

// The axes: the node and the frame, then one per render parameter the
// table plots (render_param_table() rows with PlotUse, in table order: from
// FirstParam on), then the record's costs and qualities.
enum class AxisId : std::uint8_t {
  // identity
  Node,
  Frame,
  // parameters: FirstParam .. FirstParam + kPlottedParams - 1 (param_axis())
  FirstParam,
  // cost
  Util = FirstParam + kPlottedParams,
  Samples,
  NonEmpty,
  Rays,
  ErtPercent,
  Td,
  Iterations,
  TimeMs,
  FrameMs,
  // quality
  Psnr,
  Mssim,
  Ssim,
  // the head's cost model (hidden by default)
  PredictedMs,
  // refinement at rest: the pass of a refinement frame, none for others (hidden by default)
  RefinePass,
};
inline constexpr std::size_t kAxisCount = static_cast<std::size_t>(AxisId::RefinePass) + 1;
constexpr std::size_t index_of(AxisId id) { return static_cast<std::size_t>(id); }

// The axis of a plotted parameter by its axis name ("sampleDist", "pregrad").
// A name the table does not plot is a compile-time error where constant.
constexpr AxisId param_axis(std::string_view name) {
  std::size_t i = 0;
  for (const auto& row : render_param_table()) {
    if (row.plot == PlotUse::None) continue;
    if (row.axis_name() == name) return static_cast<AxisId>(index_of(AxisId::FirstParam) + i);
    ++i;
  }
  throw "no plotted parameter of that name";  // not constant: a compile error in constant contexts
}

// Continuous: a number. Toggle: 0 (off) / 1 (on). Categorical: a small
// integer (the node index), ticks labelled with the category names.
enum class AxisKind : std::uint8_t { Continuous, Toggle, Categorical };

// One value per axis, extracted once when a record arrives; NaN = absent.
using AxisValues = std::array<double, kAxisCount>;
inline constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();

struct AxisDef {
  AxisId id;
  std::string_view key;    // stable name (settings files, CSV): the record's field name
  std::string_view label;  // what the axis is called on screen (the paper's name)
  std::string_view unit;   // "" when dimensionless
  AxisKind kind;
  // The axis value of a record; `node_index` is the record's node in the
  // model's node order (only the node axis uses it). nullopt = absent.
  std::optional<double> (*extract)(const MetricRecord& record, std::size_t node_index);
};

// Every axis, in AxisId order (axis_defs()[index_of(id)].id == id).
std::span<const AxisDef> axis_defs();
const AxisDef& axis_def(AxisId id);
std::optional<AxisId> axis_by_key(std::string_view key);

// All axis values of one record (NaN where absent).
AxisValues extract_values(const MetricRecord& record, std::size_t node_index);

enum class Scale : std::uint8_t { Linear, Log };

struct AxisSettings {
  bool visible = false;
  bool auto_range = true;
  double pad = 0.05;            // auto range: fraction of the span added at each end
  double fixed_min = 0.0, fixed_max = 1.0;  // used when !auto_range
  Scale scale = Scale::Linear;  // log is base 10
  bool inverted = false;        // data-high end at the bottom
};

// What an axis starts with: auto range, linear, not inverted; visible for the
// default twelve (node, the parameters the table shows by default: sampleDist,
// imageFactor, ert, ess, adaptive; samples, ert_percent, td, time_ms, psnr, mssim).
AxisSettings default_axis_settings(AxisId id);

// The range an axis currently spans, in data units (min < max; both > 0 on
// a log axis).
struct AxisRange {
  double min = 0.0, max = 1.0;
};

struct AxisPosition {
  enum Kind : std::uint8_t {
    Inside,    // t in [0, 1]
    Above,     // finite and above the range max
    Below,     // finite and below the range min, or <= 0 on a log axis
    Infinite,  // +inf beyond the data-high end, -inf beyond the data-low end
    Missing,   // NaN or absent: the band below everything
  } kind = Missing;
  double t = 0.0;  // position along the axis; a band's centre for the band kinds
};

// Where the bands sit, in units of the axis length, measured from the end
// they are beyond. The layout reserves room for them.
struct AxisBands {
  static constexpr double kGap = 0.06;      // between consecutive band centres
  static constexpr double kOutlier = kGap;  // Above / Below
  static constexpr double kInfinite = 2 * kGap;
  static constexpr double kMissing = 3 * kGap;  // below the bottom end
  static constexpr double kTopExtent = kInfinite + kGap / 2;  // room needed above t = 1
  static constexpr double kBottomExtent = kMissing + kGap / 2;  // room needed below t = 0
  // t of each band's centre for an axis (inversion swaps the data sides).
  static double above_t(bool inverted) { return inverted ? -kOutlier : 1.0 + kOutlier; }
  static double below_t(bool inverted) { return inverted ? 1.0 + kOutlier : -kOutlier; }
  static double pos_infinite_t(bool inverted) { return inverted ? -kInfinite : 1.0 + kInfinite; }
  static double neg_infinite_t(bool inverted) { return inverted ? 1.0 + kInfinite : -kInfinite; }
  static double missing_t() { return -kMissing; }
};

// Auto range of `values` (NaN / inf skipped; on a log axis non-positive
// values skipped too) padded by settings.pad of the span at each end, in log
// space on a log axis. Constant data c gets c -+ 5% |c| (-+0.5 around 0; on a
// log axis a factor 10^+-0.05), so it maps to the middle. No data: [0, 1]
// ([1, 10] log). Toggle and categorical axes (category_count categories) get
// [-0.5, count - 0.5] so categories sit evenly, a single one in the middle.
// Fixed ranges are returned as set.
AxisRange effective_range(const AxisDef& def, const AxisSettings& settings,
                          std::span<const double> values, std::size_t category_count);

// Position of `value` (nullopt or NaN: Missing) on an axis spanning `range`.
AxisPosition axis_position(const AxisSettings& settings, const AxisRange& range,
                           std::optional<double> value);
// The data value at axis position t in [0, 1] (the inverse of the Inside mapping).
double axis_value_at(const AxisSettings& settings, const AxisRange& range, double t);

struct Tick {
  double value = 0.0;
  double t = 0.0;  // position along the axis, in [0, 1]
  std::string label;
};
// A few nice ticks inside the range: 1-2-5 steps on a linear axis, decades
// (1-2-5 steps when under three decade ticks fit) on a log axis, every category on
// toggle / categorical axes (labels "off"/"on", or `category_names`).
std::vector<Tick> axis_ticks(const AxisDef& def, const AxisSettings& settings, const AxisRange& range,
                             std::span<const std::string> category_names, int target_count = 5);

// Short label of a tick value: up to 4 significant figures, k/M/G/T from 10^4 up.
std::string format_tick(double value, double step);

}  // namespace voltune::pcp
