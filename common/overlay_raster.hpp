#pragma once
// Draws a PlotOverlay over one node's pixels: the part of the plot's wall
// rectangle that falls on the tile at (origin_x, origin_y), antialiased
// lines by their distance to each pixel, labels in stb_easy_font's glyphs,
// all blended source-over with the overlay's opacity. CPU only: a plot of
// 100 lines x 12 axes touches ~1 % of a 2400x4096 tile (docs/wall.md).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/plot_overlay.hpp"

namespace voltune {

struct OverlayDrawStats {
  std::size_t pixels_blended = 0;  // pixel writes, counting overlaps
  bool touched = false;            // the rectangle meets the tile
};

// The size a text takes in the nodes' font at `scale` wall pixels per font
// pixel: what the wall plot's label layout measures with.
std::uint32_t overlay_text_width(std::string_view text, std::uint8_t scale);
inline constexpr std::uint32_t overlay_line_height(std::uint8_t scale) { return 12u * scale; }

// `rgba`: width x height RGBA8, rows top to bottom, the wall pixels
// [origin_x, origin_x + width) x [origin_y, origin_y + height).
OverlayDrawStats composite_overlay(const PlotOverlay& overlay, std::int64_t origin_x, std::int64_t origin_y,
                                   std::uint8_t* rgba, std::uint32_t width, std::uint32_t height);

}  // namespace voltune
