#pragma once
// The plot as a display node draws it over its tile (issue 16: the paper puts
// the parallel coordinates on the wall itself). The head sends the plot's
// geometry, not pixels: poly-lines and labels in the plot's own rectangle of
// the wall, a few kB per change instead of 7 MB of RGBA; each node draws the
// part that falls on its tile (common/overlay_raster.hpp).
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace voltune {

using Rgba8 = std::array<std::uint8_t, 4>;

// Positions inside the plot's rectangle in 1/65535 of its width and height
// (x to the right, y down): resolution-free, 2 bytes each on the wire.
inline constexpr double kOverlayUnit = 65535.0;

struct OverlayLine {
  Rgba8 rgba{255, 255, 255, 255};
  float width_px = 1.0f;  // in wall pixels, 0.25 .. 16
  std::vector<std::array<std::uint16_t, 2>> points;  // a poly-line, at least 2
};

struct OverlayText {
  std::string text;  // printable ASCII (what the node's built-in font has), up to 96 bytes
  std::array<std::uint16_t, 2> at{0, 0};  // top left, as line points
  Rgba8 rgba{255, 255, 255, 255};
  std::uint8_t scale = 2;  // wall pixels per font pixel (glyphs are about 6 x 12 font pixels), 1 .. 8
};

struct PlotOverlay {
  bool visible = false;
  std::int32_t x = 0, y = 0;           // the rectangle in wall pixels (may reach past the wall)
  std::uint32_t width = 0, height = 0;  // 1 .. 65536 each when visible
  double opacity = 0.85;                // multiplies every alpha below, 0 .. 1
  Rgba8 background{12, 12, 16, 170};    // the panel under the plot
  std::vector<OverlayLine> lines;
  std::vector<OverlayText> texts;
};

// Limits that keep one overlay inside one event message (64 KiB).
inline constexpr std::size_t kMaxOverlayLines = 4096;
inline constexpr std::size_t kMaxOverlayPoints = 7000;  // all lines together: ~43 kB of base64 with headers
inline constexpr std::size_t kMaxOverlayTexts = 256;
inline constexpr std::size_t kMaxOverlayText = 96;

// The lines as bytes (per line: r g b a, width in 1/16 px as u8, point count
// as u16, then x y as u16 each; little endian) and back. decode names what is
// wrong ("<what>: line 3: ...") and never reads past `bytes`.
std::vector<std::uint8_t> encode_overlay_lines(const std::vector<OverlayLine>& lines);
Result<std::vector<OverlayLine>> decode_overlay_lines(std::span<const std::uint8_t> bytes, const std::string& what);

// Every limit above and the rectangle; the error names the field.
Status validate_overlay(const PlotOverlay& overlay, const std::string& what);

}  // namespace voltune
