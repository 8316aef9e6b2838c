#include "head/pcp/overlay_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <string>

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
  return p;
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
  // Text in the node's font: 2 wall pixels per font pixel from 480 px of
  // plot height up, glyphs ~12 font pixels tall.
  const std::uint8_t scale = static_cast<std::uint8_t>(std::clamp(std::lround(h / 360.0f), 1L, 8L));
  const float text_h = 12.0f * scale;
  Margins m;
  m.left = 12.0f * 6.0f * scale;  // room for the first axis' tick labels
  m.right = 24.0f * scale;
  m.top = 2.0f * text_h + 8.0f;
  m.bottom = text_h;
  const float line_w = std::max(1.0f, h / 500.0f);
  const auto point = [&](float x, float y) { return std::array<std::uint16_t, 2>{unit(x, w), unit(y, h)}; };
  const auto text = [&](std::string s, float x, float y, Rgba8 c) {
    if (s.size() > kMaxOverlayText) s.resize(kMaxOverlayText);
    for (char& ch : s) if (ch < 32 || ch > 126) ch = '?';
    if (o.texts.size() < kMaxOverlayTexts) o.texts.push_back({std::move(s), point(x, y), c, scale});
  };
  // The axes first (they always fit), then the newest lines within what is
  // left of the message's limits, drawn oldest first as the GUI does (the
  // newest on top): a plot past the limits loses its oldest frames, never
  // the current one.
  std::vector<OverlayLine> axis_lines;
  const Rgba8 axis{220, 220, 220, 255}, tick{200, 200, 200, 200};
  std::size_t i = 0;
  for (const AxisGeometry& a : model.axes_layout(w, h, m)) {
    axis_lines.push_back({axis, line_w, {point(a.x, a.y_top), point(a.x, a.y_bottom)}});
    std::string label(a.label);
    // Staggered in two rows so neighbours do not overlap.
    text(label, a.x - 3.0f * scale * static_cast<float>(label.size()), (i++ % 2 == 0) ? 2.0f : 2.0f + text_h, axis);
    for (const TickGeometry& t : a.ticks) {
      axis_lines.push_back({tick, line_w, {point(a.x - 4.0f * scale, t.y), point(a.x, t.y)}});
      text(t.label, a.x - 6.0f * scale * static_cast<float>(t.label.size() + 1), t.y - 0.5f * text_h, tick);
    }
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
