#include "head/pcp/overlay_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/overlay_raster.hpp"

namespace voltune::pcp {

namespace {

std::uint16_t unit(float v, float extent) {
  const double u = extent > 0.0f ? std::clamp(static_cast<double>(v) / static_cast<double>(extent), 0.0, 1.0) : 0.0;
  return static_cast<std::uint16_t>(std::lround(u * kOverlayUnit));
}

Rgba8 rgba8(const Rgba& c, float alpha_scale = 1.0f) {
  const auto b = [](float v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
  return {b(c.r), b(c.g), b(c.b), b(c.a * alpha_scale)};
}

}  // namespace

OverlayPlacement default_placement(std::uint32_t wall_width, std::uint32_t wall_height) {
  const double s = static_cast<double>(wall_height) / 4096.0;
  OverlayPlacement p;
  p.width = std::min(wall_width, std::max<std::uint32_t>(320, static_cast<std::uint32_t>(std::lround(1760 * s))));
  p.height = std::min(wall_height, std::max<std::uint32_t>(180, static_cast<std::uint32_t>(std::lround(1000 * s))));
  p.x = 0;
  p.y = static_cast<std::int32_t>((wall_height - p.height) / 2);
  p.wall_width = wall_width;
  p.wall_height = wall_height;
  return p;
}

std::uint8_t overlay_text_scale(std::uint32_t height) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(static_cast<float>(height) / 360.0f), 1L, 8L));
}

LabelArea overlay_label_area(const OverlayPlacement& p) {
  LabelArea a{0.0f, 0.0f, static_cast<float>(p.width), static_cast<float>(p.height)};
  if (p.wall_width > 0) {
    a.x0 = static_cast<float>(std::max<std::int64_t>(0, -std::int64_t{p.x}));
    a.x1 = static_cast<float>(std::clamp<std::int64_t>(std::int64_t{p.wall_width} - p.x, 0, p.width));
  }
  if (p.wall_height > 0) {
    a.y0 = static_cast<float>(std::max<std::int64_t>(0, -std::int64_t{p.y}));
    a.y1 = static_cast<float>(std::clamp<std::int64_t>(std::int64_t{p.wall_height} - p.y, 0, p.height));
  }
  return a;
}

PlotLabels overlay_labels(const PcpModel& model, const OverlayPlacement& placement) {
  const std::uint8_t scale = overlay_text_scale(placement.height);
  TextMeasure font;
  font.line_height = static_cast<float>(overlay_line_height(scale));
  font.width = [scale](std::string_view s) { return static_cast<float>(overlay_text_width(s, scale)); };
  LabelStyle style;
  style.gap = 2.0f * scale;
  style.tick_length = 4.0f * scale;
  return layout_plot_labels(model, static_cast<float>(placement.width), static_cast<float>(placement.height), font,
                            overlay_label_area(placement), style);
}

PlotOverlay make_plot_overlay(const PcpModel& model, const OverlayPlacement& placement) {
  PlotOverlay o;
  o.visible = placement.visible;
  o.x = placement.x;
  o.y = placement.y;
  o.width = placement.width;
  o.height = placement.height;
  o.opacity = placement.opacity;
  const auto w = static_cast<float>(placement.width), h = static_cast<float>(placement.height);
  const std::uint8_t scale = overlay_text_scale(placement.height);
  const PlotLabels labels = overlay_labels(model, placement);
  const Margins& m = labels.margins;
  const float line_w = std::max(1.0f, h / 500.0f);
  const auto point = [&](float x, float y) { return std::array<std::uint16_t, 2>{unit(x, w), unit(y, h)}; };
  // The axes first (they always fit), then the newest lines within what is
  // left of the message's limits, drawn oldest first as the GUI does (the
  // newest on top): a plot past the limits loses its oldest frames, never
  // the current one.
  std::vector<OverlayLine> axis_lines;
  const Rgba8 axis{220, 220, 220, 255}, tick{200, 200, 200, 200}, band{170, 170, 190, 255};
  for (const AxisGeometry& a : labels.axes) {
    axis_lines.push_back({axis, line_w, {point(a.x, a.y_top), point(a.x, a.y_bottom)}});
    for (const TickGeometry& t : a.ticks) {
      axis_lines.push_back({tick, line_w, {point(a.x - 4.0f * scale, t.y), point(a.x, t.y)}});
    }
  }
  for (const LabelBox& b : labels.labels) {
    if (o.texts.size() == kMaxOverlayTexts) break;
    std::string s = b.text.substr(0, kMaxOverlayText);
    for (char& ch : s) if (ch < 32 || ch > 126) ch = '?';
    const Rgba8 c = b.role == LabelBox::Role::AxisName ? axis : b.role == LabelBox::Role::Tick ? tick : band;
    o.texts.push_back({std::move(s), point(b.x, b.y), c, scale});
  }
  const std::vector<PolylineGeometry> layout = model.layout(w, h, m);
  const std::size_t point_room = kMaxOverlayPoints - std::min(kMaxOverlayPoints, 2 * axis_lines.size());
  const std::size_t line_room = kMaxOverlayLines - std::min(kMaxOverlayLines, axis_lines.size());
  std::size_t points = 0, first = layout.size();
  while (first > 0 && points + layout[first - 1].points.size() <= point_room && layout.size() - first < line_room) {
    points += layout[--first].points.size();
  }
  for (std::size_t k = first; k < layout.size(); ++k) {
    const PolylineGeometry& g = layout[k];
    if (g.points.size() < 2) continue;
    OverlayLine l;
    l.rgba = rgba8(g.colour, g.selected ? 1.0f : 0.25f);
    l.width_px = line_w;
    for (const Point2& p : g.points) l.points.push_back(point(p.x, p.y));
    o.lines.push_back(std::move(l));
  }
  o.lines.insert(o.lines.end(), axis_lines.begin(), axis_lines.end());
  return o;
}

}  // namespace voltune::pcp
