#include "common/overlay_raster.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include <stb/stb_easy_font.h>

namespace voltune {

namespace {

// The target: pixels and where they sit on the wall, clipped to the
// overlay's rectangle (nothing of the plot spills out of its panel).
struct Canvas {
  std::uint8_t* rgba;
  std::int64_t x0, y0;           // wall position of pixel (0, 0)
  std::int64_t width, height;
  std::int64_t cx0, cy0, cx1, cy1;  // clip, in pixel indices [c0, c1)
  double opacity;
  std::size_t blended = 0;

  // Source-over in 8.8 fixed point: a background panel of 1760x1000 is 1.8 M
  // of these per frame.
  void blend(std::int64_t px, std::int64_t py, const Rgba8& c, double coverage) {
    if (px < cx0 || py < cy0 || px >= cx1 || py >= cy1) return;
    const auto a = static_cast<std::uint32_t>(coverage * opacity * c[3] * (256.0 / 255.0) + 0.5);
    if (a == 0) return;
    std::uint8_t* p = rgba + 4 * (static_cast<std::size_t>(py) * static_cast<std::size_t>(width) + static_cast<std::size_t>(px));
    for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>((p[k] * (256 - a) + c[k] * a + 128) >> 8);
    p[3] = 255;
    ++blended;
  }
};

double d(std::int64_t i) { return static_cast<double>(i); }

double distance_to_segment(double px, double py, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay;
  const double len2 = dx * dx + dy * dy;
  const double t = len2 > 0.0 ? std::clamp(((px - ax) * dx + (py - ay) * dy) / len2, 0.0, 1.0) : 0.0;
  const double ex = px - (ax + t * dx), ey = py - (ay + t * dy);
  return std::sqrt(ex * ex + ey * ey);
}

// One segment in pixel coordinates (pixel centres at +0.5): along the major
// axis one column (or row) at a time, only the pixels within half the width
// plus half a pixel of the line, coverage from the perpendicular distance
// (the distance to the nearer end past either end).
void draw_segment(Canvas& cv, double ax, double ay, double bx, double by, double width, const Rgba8& c) {
  const double half = 0.5 * width;
  const bool steep = std::abs(by - ay) > std::abs(bx - ax);
  // (u, v): u along the major axis.
  const double ua = steep ? ay : ax, va = steep ? ax : ay, ub = steep ? by : bx, vb = steep ? bx : by;
  const double du = ub - ua, dv = vb - va;
  const double len = std::sqrt(du * du + dv * dv);
  if (!(len > 0.0)) return;
  const double nu = -dv / len, nv = du / len;  // unit normal
  const double slope = du != 0.0 ? dv / du : 0.0;
  const double reach = (half + 0.5) * std::sqrt(1.0 + slope * slope) + 0.5;
  const double u0 = std::min(ua, ub), u1 = std::max(ua, ub);
  const std::int64_t clip_lo = steep ? cv.cy0 : cv.cx0, clip_hi = steep ? cv.cy1 : cv.cx1;
  const auto lo = std::max(static_cast<std::int64_t>(std::floor(u0 - half - 1.0)), clip_lo);
  const auto hi = std::min(static_cast<std::int64_t>(std::ceil(u1 + half + 1.0)), clip_hi);
  for (std::int64_t u = lo; u < hi; ++u) {
    const double uc = d(u) + 0.5;
    const bool inside = uc >= u0 && uc <= u1;
    const double vc = va + slope * (std::clamp(uc, u0, u1) - ua);
    const auto v_lo = static_cast<std::int64_t>(std::floor(vc - reach)), v_hi = static_cast<std::int64_t>(std::ceil(vc + reach));
    for (std::int64_t v = v_lo; v <= v_hi; ++v) {
      const double pu = uc, pv = d(v) + 0.5;
      double dist = std::abs((pu - ua) * nu + (pv - va) * nv);
      // Near the ends the projection may fall outside the segment: there the
      // distance to the end point.
      if (!inside || std::abs(uc - ua) < 2.0 * reach || std::abs(uc - ub) < 2.0 * reach) {
        dist = distance_to_segment(pu, pv, ua, va, ub, vb);
      }
      const double coverage = std::clamp(half + 0.5 - dist, 0.0, 1.0);
      if (coverage > 0.0) cv.blend(steep ? v : u, steep ? u : v, c, coverage);
    }
  }
}

void fill_rect(Canvas& cv, double x0, double y0, double x1, double y1, const Rgba8& c) {
  const auto ix0 = std::max(static_cast<std::int64_t>(std::floor(x0)), cv.cx0);
  const auto iy0 = std::max(static_cast<std::int64_t>(std::floor(y0)), cv.cy0);
  const auto ix1 = std::min(static_cast<std::int64_t>(std::ceil(x1)), cv.cx1);
  const auto iy1 = std::min(static_cast<std::int64_t>(std::ceil(y1)), cv.cy1);
  for (std::int64_t y = iy0; y < iy1; ++y) {
    const double cy = std::clamp(std::min(d(y + 1), y1) - std::max(d(y), y0), 0.0, 1.0);
    for (std::int64_t x = ix0; x < ix1; ++x) {
      const double cx = std::clamp(std::min(d(x + 1), x1) - std::max(d(x), x0), 0.0, 1.0);
      cv.blend(x, y, c, cx * cy);
    }
  }
}

// The panel under the plot: whole pixels (the rectangle is in whole wall
// pixels), one alpha for all, red and blue in one multiply, green in another
// (RGBA8 read as a little-endian uint32: 0xAABBGGRR), rows at a time.
void fill_panel(Canvas& cv, const Rgba8& c) {
  const auto a = static_cast<std::uint32_t>(cv.opacity * c[3] * (256.0 / 255.0) + 0.5);
  if (a == 0) return;
  const std::uint32_t keep = 256 - a;
  const std::uint32_t rb_add = ((std::uint32_t{c[2]} << 16) | c[0]) * a + 0x00800080u;
  const std::uint32_t g_add = (std::uint32_t{c[1]} << 8) * a + 0x00008000u;
  for (std::int64_t y = cv.cy0; y < cv.cy1; ++y) {
    std::uint8_t* row = cv.rgba + 4 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(cv.width) + static_cast<std::size_t>(cv.cx0));
    const auto n = static_cast<std::size_t>(cv.cx1 - cv.cx0);
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t p;
      std::memcpy(&p, row + 4 * i, 4);
      const std::uint32_t rb = (((p & 0x00FF00FFu) * keep + rb_add) >> 8) & 0x00FF00FFu;
      const std::uint32_t g = (((p & 0x0000FF00u) * keep + g_add) >> 8) & 0x0000FF00u;
      p = rb | g | 0xFF000000u;
      std::memcpy(row + 4 * i, &p, 4);
    }
    cv.blended += n;
  }
}

}  // namespace

std::uint32_t overlay_text_width(std::string_view text, std::uint8_t scale) {
  std::vector<char> s(text.begin(), text.end());
  for (char& c : s)
    if (c < 32 || c > 126) c = '?';  // as the overlay sends it
  s.push_back('\0');
  return static_cast<std::uint32_t>(stb_easy_font_width(s.data())) * scale;
}

OverlayDrawStats composite_overlay(const PlotOverlay& o, std::int64_t origin_x, std::int64_t origin_y,
                                   std::uint8_t* rgba, std::uint32_t width, std::uint32_t height) {
  OverlayDrawStats stats;
  if (!o.visible || o.width == 0 || o.height == 0 || o.opacity <= 0.0) return stats;
  Canvas cv{rgba, origin_x, origin_y, width, height,
            std::max<std::int64_t>(0, o.x - origin_x), std::max<std::int64_t>(0, o.y - origin_y),
            std::min<std::int64_t>(width, o.x + std::int64_t{o.width} - origin_x),
            std::min<std::int64_t>(height, o.y + std::int64_t{o.height} - origin_y), o.opacity};
  if (cv.cx0 >= cv.cx1 || cv.cy0 >= cv.cy1) return stats;
  stats.touched = true;
  // Rectangle-relative units to this canvas's pixels.
  const double sx = o.width / kOverlayUnit, sy = o.height / kOverlayUnit;
  const double ox = d(o.x - origin_x), oy = d(o.y - origin_y);
  const auto px = [&](std::uint16_t u) { return ox + u * sx; };
  const auto py = [&](std::uint16_t v) { return oy + v * sy; };
  fill_panel(cv, o.background);
  for (const OverlayLine& l : o.lines) {
    for (std::size_t i = 1; i < l.points.size(); ++i) {
      draw_segment(cv, px(l.points[i - 1][0]), py(l.points[i - 1][1]), px(l.points[i][0]), py(l.points[i][1]),
                   l.width_px, l.rgba);
    }
  }
  std::vector<char> text;
  std::vector<unsigned char> quads(16 * 4 * 4 * (kMaxOverlayText + 1) * 4);
  for (const OverlayText& t : o.texts) {
    text.assign(t.text.begin(), t.text.end());
    text.push_back('\0');
    // stb_easy_font's quads: 4 vertices of (x, y, z, colour) = 16 bytes each, font units.
    const int n = stb_easy_font_print(0.0f, 0.0f, text.data(), nullptr, quads.data(), static_cast<int>(quads.size()));
    const double x0 = px(t.at[0]), y0 = py(t.at[1]);
    for (int q = 0; q < n; ++q) {
      const auto* v = reinterpret_cast<const float*>(quads.data() + 64 * q);
      const double qx0 = std::min(v[0], v[8]), qx1 = std::max(v[0], v[8]);
      const double qy0 = std::min(v[1], v[9]), qy1 = std::max(v[1], v[9]);
      fill_rect(cv, x0 + qx0 * t.scale, y0 + qy0 * t.scale, x0 + qx1 * t.scale, y0 + qy1 * t.scale, t.rgba);
    }
  }
  stats.pixels_blended = cv.blended;
  return stats;
}

}  // namespace voltune
