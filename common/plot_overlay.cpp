#include "common/plot_overlay.hpp"

#include <algorithm>
#include <cmath>

namespace voltune {

namespace {

void put16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}

std::uint8_t width_code(float width_px) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(width_px * 16.0f), 4L, 255L));
}

}  // namespace

std::vector<std::uint8_t> encode_overlay_lines(const std::vector<OverlayLine>& lines) {
  std::vector<std::uint8_t> out;
  for (const OverlayLine& l : lines) {
    out.insert(out.end(), l.rgba.begin(), l.rgba.end());
    out.push_back(width_code(l.width_px));
    put16(out, static_cast<std::uint16_t>(std::min<std::size_t>(l.points.size(), 0xFFFF)));
    for (std::size_t i = 0; i < std::min<std::size_t>(l.points.size(), 0xFFFF); ++i) {
      put16(out, l.points[i][0]);
      put16(out, l.points[i][1]);
    }
  }
  return out;
}

Result<std::vector<OverlayLine>> decode_overlay_lines(std::span<const std::uint8_t> bytes, const std::string& what) {
  std::vector<OverlayLine> lines;
  std::size_t at = 0, points = 0;
  const auto u16 = [&](std::size_t i) { return static_cast<std::uint16_t>(bytes[i] | (bytes[i + 1] << 8)); };
  while (at < bytes.size()) {
    const std::string where = what + ": line " + std::to_string(lines.size());
    if (lines.size() == kMaxOverlayLines) return make_error(where + ": more than " + std::to_string(kMaxOverlayLines) + " lines");
    if (bytes.size() - at < 7) return make_error(where + ": truncated header (" + std::to_string(bytes.size() - at) + " of 7 bytes)");
    OverlayLine l;
    std::copy_n(bytes.begin() + static_cast<std::ptrdiff_t>(at), 4, l.rgba.begin());
    l.width_px = static_cast<float>(bytes[at + 4]) / 16.0f;
    const std::size_t n = u16(at + 5);
    at += 7;
    if (l.width_px < 0.25f) return make_error(where + ": width " + std::to_string(l.width_px) + " px is below 0.25");
    if (n < 2) return make_error(where + ": " + std::to_string(n) + " point(s), a line needs at least 2");
    points += n;
    if (points > kMaxOverlayPoints) return make_error(where + ": more than " + std::to_string(kMaxOverlayPoints) + " points in all");
    if (bytes.size() - at < 4 * n) {
      return make_error(where + ": truncated points (" + std::to_string(bytes.size() - at) + " of " + std::to_string(4 * n) + " bytes)");
    }
    l.points.resize(n);
    for (std::size_t i = 0; i < n; ++i, at += 4) l.points[i] = {u16(at), u16(at + 2)};
    lines.push_back(std::move(l));
  }
  return lines;
}

Status validate_overlay(const PlotOverlay& o, const std::string& what) {
  if (!(o.opacity >= 0.0 && o.opacity <= 1.0)) return make_error(what + ": opacity " + std::to_string(o.opacity) + " is outside [0, 1]");
  if (o.visible && (o.width < 1 || o.height < 1 || o.width > 65536 || o.height > 65536)) {
    return make_error(what + ": rect " + std::to_string(o.width) + "x" + std::to_string(o.height) + " must be 1..65536 on each side");
  }
  if (o.lines.size() > kMaxOverlayLines) return make_error(what + ": more than " + std::to_string(kMaxOverlayLines) + " lines");
  std::size_t points = 0;
  for (std::size_t i = 0; i < o.lines.size(); ++i) {
    if (o.lines[i].points.size() < 2) return make_error(what + ": lines[" + std::to_string(i) + "]: a line needs at least 2 points");
    if (!(o.lines[i].width_px >= 0.25f && o.lines[i].width_px <= 16.0f)) {
      return make_error(what + ": lines[" + std::to_string(i) + "]: width must be 0.25..16 px");
    }
    points += o.lines[i].points.size();
  }
  if (points > kMaxOverlayPoints) return make_error(what + ": " + std::to_string(points) + " points exceed " + std::to_string(kMaxOverlayPoints));
  if (o.texts.size() > kMaxOverlayTexts) return make_error(what + ": more than " + std::to_string(kMaxOverlayTexts) + " texts");
  for (std::size_t i = 0; i < o.texts.size(); ++i) {
    const OverlayText& t = o.texts[i];
    const std::string at = what + ": texts[" + std::to_string(i) + "]";
    if (t.text.size() > kMaxOverlayText) return make_error(at + ": longer than " + std::to_string(kMaxOverlayText) + " bytes");
    if (std::any_of(t.text.begin(), t.text.end(), [](char c) { return c < 32 || c > 126; })) {
      return make_error(at + ": only printable ASCII is drawn");
    }
    if (t.scale < 1 || t.scale > 8) return make_error(at + ": scale must be 1..8");
  }
  return ok_status();
}

}  // namespace voltune
