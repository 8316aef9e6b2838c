#include "head/pcp/axes.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <utility>

namespace voltune::pcp {

namespace {

std::optional<double> count(const std::optional<std::uint64_t>& v) {
  if (!v) return std::nullopt;
  return static_cast<double>(*v);
}

using K = AxisKind;
using R = MetricRecord;

// The plotted parameters' rows, in table order.
constexpr auto kPlottedRows = [] {
  std::array<std::size_t, kPlottedParams> rows{};
  std::size_t n = 0;
  for (std::size_t i = 0; i < render_param_table().size(); ++i) {
    if (render_param_table()[i].plot != PlotUse::None) rows[n++] = i;
  }
  return rows;
}();

constexpr const ParamRow& plotted_row(std::size_t i) { return render_param_table()[kPlottedRows[i]]; }

template <std::size_t I>
std::optional<double> extract_param(const R& r, std::size_t) {
  constexpr const ParamRow& row = plotted_row(I);
  if constexpr (row.plot_value == nullptr) {
    return row.get(r.params, 0);
  } else {
    return row.plot_value(r.params, r.variant);  // what ran, not what was asked
  }
}

template <std::size_t... I>
constexpr std::array<AxisDef, kPlottedParams> param_defs(std::index_sequence<I...>) {
  return {{AxisDef{static_cast<AxisId>(index_of(AxisId::FirstParam) + I), plotted_row(I).axis_name(),
                   plotted_row(I).axis_name(), plotted_row(I).unit,
                   plotted_row(I).plot == PlotUse::Toggle ? K::Toggle : K::Continuous, &extract_param<I>}...}};
}

constexpr std::array<AxisDef, 2> kIdentityDefs{{
    {AxisId::Node, "node", "node", "", K::Categorical,
     [](const R&, std::size_t n) -> std::optional<double> { return static_cast<double>(n); }},
    {AxisId::Frame, "frame_id", "frame", "", K::Continuous,
     [](const R& r, std::size_t) -> std::optional<double> { return static_cast<double>(r.frame_id); }},
}};

constexpr std::array<AxisDef, 14> kMeasureDefs{{
    {AxisId::Util, "util", "util", "%", K::Continuous,
     [](const R& r, std::size_t) { return r.util; }},
    {AxisId::Samples, "samples", "samples", "", K::Continuous,
     [](const R& r, std::size_t) { return count(r.samples); }},
    {AxisId::NonEmpty, "non_empty", "non_empty", "", K::Continuous,
     [](const R& r, std::size_t) { return count(r.non_empty); }},
    {AxisId::Rays, "rays", "rays", "", K::Continuous,
     [](const R& r, std::size_t) { return count(r.rays); }},
    {AxisId::ErtPercent, "ert_percent", "ert_percent", "%", K::Continuous,
     [](const R& r, std::size_t) { return r.ert_percent; }},
    {AxisId::Td, "td", "td", "", K::Continuous,
     [](const R& r, std::size_t) { return count(r.td); }},
    {AxisId::Iterations, "iterations", "iterations", "", K::Continuous,
     [](const R& r, std::size_t) { return count(r.iterations); }},
    {AxisId::TimeMs, "time_ms", "time", "ms", K::Continuous,
     [](const R& r, std::size_t) { return r.time_ms; }},
    {AxisId::FrameMs, "frame_ms", "frame time", "ms", K::Continuous,
     [](const R& r, std::size_t) -> std::optional<double> { return r.frame_ms; }},
    {AxisId::Psnr, "psnr", "PSNR", "dB", K::Continuous,
     [](const R& r, std::size_t) { return r.psnr; }},
    {AxisId::Mssim, "mssim", "MS-SSIM", "", K::Continuous,
     [](const R& r, std::size_t) { return r.mssim; }},
    {AxisId::Ssim, "ssim", "SSIM", "", K::Continuous,
     [](const R& r, std::size_t) { return r.ssim; }},
    {AxisId::PredictedMs, "predicted_ms", "predicted time", "ms", K::Continuous,
     [](const R& r, std::size_t) { return r.predicted_ms; }},
    {AxisId::RefinePass, "refine_pass", "refinement pass", "", K::Continuous,
     [](const R& r, std::size_t) { return count(r.refine_pass); }},
}};

// The one list of axes: identity, the table's parameters, the measures.
constexpr auto kDefs = [] {
  std::array<AxisDef, kAxisCount> all{};
  std::size_t n = 0;
  for (const auto& d : kIdentityDefs) all[n++] = d;
  for (const auto& d : param_defs(std::make_index_sequence<kPlottedParams>{})) all[n++] = d;
  for (const auto& d : kMeasureDefs) all[n++] = d;
  return all;
}();

constexpr bool table_in_id_order() {
  for (std::size_t i = 0; i < kAxisCount; ++i)
    if (index_of(kDefs[i].id) != i) return false;
  return true;
}

// 1, 2 or 5 times a power of ten, nearest above `raw`.
double nice_step(double raw) {
  if (!(raw > 0.0) || !std::isfinite(raw)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / p;
  const double m = f <= 1.0 ? 1.0 : f <= 2.0 ? 2.0 : f <= 5.0 ? 5.0 : 10.0;
  return m * p;
}

void push_tick(std::vector<Tick>& ticks, const AxisSettings& s, const AxisRange& r, double value,
               std::string label) {
  const AxisPosition p = axis_position(s, r, value);
  if (p.kind != AxisPosition::Inside) return;
  ticks.push_back({value, p.t, std::move(label)});
}

std::vector<Tick> linear_ticks(const AxisDef& def, const AxisSettings& s, const AxisRange& r, int target,
                               bool positive_only) {
  std::vector<Tick> ticks;
  double step = nice_step((r.max - r.min) / std::max(1, target));
  const ParamRow* row = find_param(def.key);
  if (def.id == AxisId::Frame || (row != nullptr && row->kind == ParamKind::Unsigned)) step = std::max(step, 1.0);
  const double first = std::ceil(r.min / step - 1e-9);
  const double last = std::floor(r.max / step + 1e-9);
  if (!(last - first < 1000.0)) return ticks;  // NaN or absurd: no ticks
  for (double k = first; k <= last; k += 1.0) {
    double v = k * step;
    if (std::abs(v) < step * 1e-9) v = 0.0;
    if (positive_only && v <= 0.0) continue;
    push_tick(ticks, s, r, v, format_tick(v, step));
  }
  return ticks;
}

std::vector<Tick> log_ticks(const AxisDef& def, const AxisSettings& s, const AxisRange& r, int target) {
  std::vector<Tick> ticks;
  const double lmin = std::log10(r.min), lmax = std::log10(r.max);
  const double dmin = std::ceil(lmin - 1e-9), dmax = std::floor(lmax + 1e-9);
  const double decades = dmax - dmin + 1.0;
  if (decades >= 3.0 && decades < 700.0) {
    const double every = std::max(1.0, std::ceil(decades / std::max(1, 2 * target)));
    for (double d = dmin; d <= dmax; d += every) {
      const double v = std::pow(10.0, d);
      push_tick(ticks, s, r, v, format_tick(v, v));
    }
    return ticks;
  }
  if (std::isfinite(lmin) && std::isfinite(lmax)) {
    for (double d = std::floor(lmin); d <= dmax + 1.0; d += 1.0) {
      const double p = std::pow(10.0, d);
      for (double m : {1.0, 2.0, 5.0}) push_tick(ticks, s, r, m * p, format_tick(m * p, p));
    }
  }
  if (ticks.size() >= 2) return ticks;
  return linear_ticks(def, s, r, target, true);
}

}  // namespace

static_assert(table_in_id_order(), "kDefs must list the axes in AxisId order");

std::span<const AxisDef> axis_defs() { return kDefs; }

const AxisDef& axis_def(AxisId id) { return kDefs[index_of(id)]; }

std::optional<AxisId> axis_by_key(std::string_view key) {
  for (const auto& d : kDefs)
    if (d.key == key) return d.id;
  return std::nullopt;
}

AxisValues extract_values(const MetricRecord& record, std::size_t node_index) {
  AxisValues v;
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    const std::optional<double> x = kDefs[i].extract(record, node_index);
    v[i] = x ? *x : kMissing;
  }
  return v;
}

AxisSettings default_axis_settings(AxisId id) {
  AxisSettings s;
  const std::size_t i = index_of(id);
  if (i >= index_of(AxisId::FirstParam) && i < index_of(AxisId::Util)) {
    s.visible = plotted_row(i - index_of(AxisId::FirstParam)).plot_shown;
    return s;
  }
  switch (id) {
    case AxisId::Node:
    case AxisId::Samples:
    case AxisId::ErtPercent:
    case AxisId::Td:
    case AxisId::TimeMs:
    case AxisId::Psnr:
    case AxisId::Mssim:
      s.visible = true;
      break;
    default:
      break;
  }
  return s;
}

AxisRange effective_range(const AxisDef& def, const AxisSettings& s, std::span<const double> values,
                          std::size_t category_count) {
  if (!s.auto_range) return {s.fixed_min, s.fixed_max};
  if (def.kind != AxisKind::Continuous) {
    const std::size_t n = def.kind == AxisKind::Toggle ? 2 : std::max<std::size_t>(1, category_count);
    return {-0.5, static_cast<double>(n) - 0.5};
  }
  const bool log = s.scale == Scale::Log;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : values) {
    if (!std::isfinite(v) || (log && v <= 0.0)) continue;
    const double x = log ? std::log10(v) : v;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  if (lo > hi) return log ? AxisRange{1.0, 10.0} : AxisRange{0.0, 1.0};
  if (hi - lo <= 1e-12 * std::max(1.0, std::abs(lo))) {
    if (log) return {std::pow(10.0, lo - 0.05), std::pow(10.0, lo + 0.05)};
    const double d = lo == 0.0 ? 0.5 : 0.05 * std::abs(lo);
    return {lo - d, lo + d};
  }
  const double pad = std::max(0.0, s.pad) * (hi - lo);
  lo -= pad;
  hi += pad;
  if (log) return {std::pow(10.0, lo), std::pow(10.0, hi)};
  return {lo, hi};
}

AxisPosition axis_position(const AxisSettings& s, const AxisRange& r, std::optional<double> value) {
  using P = AxisPosition;
  if (!value || std::isnan(*value)) return {P::Missing, AxisBands::missing_t()};
  const double v = *value;
  const bool inv = s.inverted;
  if (std::isinf(v)) return {P::Infinite, v > 0 ? AxisBands::pos_infinite_t(inv) : AxisBands::neg_infinite_t(inv)};
  double u = 0.5;
  if (s.scale == Scale::Log) {
    if (v <= 0.0) return {P::Below, AxisBands::below_t(inv)};
    const double a = std::log10(r.min), b = std::log10(r.max);
    if (b > a) u = (std::log10(v) - a) / (b - a);
  } else if (r.max > r.min) {
    u = (v - r.min) / (r.max - r.min);
  }
  constexpr double kEps = 1e-9;
  if (u > 1.0 + kEps) return {P::Above, AxisBands::above_t(inv)};
  if (u < -kEps) return {P::Below, AxisBands::below_t(inv)};
  u = std::clamp(u, 0.0, 1.0);
  return {P::Inside, inv ? 1.0 - u : u};
}

double axis_value_at(const AxisSettings& s, const AxisRange& r, double t) {
  const double u = s.inverted ? 1.0 - t : t;
  if (s.scale == Scale::Log) {
    const double a = std::log10(r.min), b = std::log10(r.max);
    return std::pow(10.0, a + u * (b - a));
  }
  return r.min + u * (r.max - r.min);
}

std::vector<Tick> axis_ticks(const AxisDef& def, const AxisSettings& s, const AxisRange& r,
                             std::span<const std::string> category_names, int target_count) {
  std::vector<Tick> ticks;
  if (!(r.max > r.min)) return ticks;
  if (def.kind == AxisKind::Toggle) {
    push_tick(ticks, s, r, 0.0, "off");
    push_tick(ticks, s, r, 1.0, "on");
    return ticks;
  }
  if (def.kind == AxisKind::Categorical) {
    const double first = std::max(0.0, std::ceil(r.min - 1e-9));
    const double last = std::floor(r.max + 1e-9);
    for (double k = first; k <= last && k - first < 1000.0; k += 1.0) {
      const auto i = static_cast<std::size_t>(k);
      push_tick(ticks, s, r, k, i < category_names.size() ? category_names[i] : std::to_string(i));
    }
    return ticks;
  }
  if (s.scale == Scale::Log && r.min > 0.0) return log_ticks(def, s, r, target_count);
  return linear_ticks(def, s, r, target_count, false);
}

std::string format_tick(double value, double step) {
  if (value == 0.0) return "0";
  if (!std::isfinite(value)) return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
  const double a = std::abs(value);
  char buf[48];
  if (a < 1e-3) {
    std::snprintf(buf, sizeof buf, "%.3g", value);
    return buf;
  }
  static constexpr struct { double scale; const char* suffix; } kSi[] = {
      {1e12, "T"}, {1e9, "G"}, {1e6, "M"}, {1e3, "k"}};
  double scale = 1.0;
  const char* suffix = "";
  if (a >= 1e4) {
    for (const auto& si : kSi) {
      if (a >= si.scale) {
        scale = si.scale;
        suffix = si.suffix;
        break;
      }
    }
  }
  if (a >= 1e15) {
    std::snprintf(buf, sizeof buf, "%.3g", value);
    return buf;
  }
  const double scaled_step = std::abs(step) / scale;
  int decimals = 0;
  if (scaled_step > 0.0 && std::isfinite(scaled_step))
    decimals = std::clamp(static_cast<int>(-std::floor(std::log10(scaled_step) + 1e-9)), 0, 6);
  std::snprintf(buf, sizeof buf, "%.*f%s", decimals, value / scale, suffix);
  return buf;
}

}  // namespace voltune::pcp
