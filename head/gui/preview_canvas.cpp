#include "head/gui/preview_canvas.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace voltune::gui {

PreviewSize preview_size(const WallConfig& wall, std::uint32_t preview_width) {
  PreviewSize s;
  s.width = std::clamp<std::uint32_t>(preview_width, 1, protocol::kMaxPreviewWidth);
  s.scale = static_cast<double>(s.width) / static_cast<double>(std::max(1u, wall.wall_width));
  s.height = std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::lround(wall.wall_height * s.scale)));
  return s;
}

PixelRect tile_in_preview(const WallConfig& wall, std::size_t node, std::uint32_t preview_width) {
  const PreviewSize s = preview_size(wall, preview_width);
  const PixelRect& t = wall.nodes[node].tile;
  const auto scaled = [&](std::uint32_t v) { return static_cast<std::uint32_t>(std::lround(v * s.scale)); };
  PixelRect r;
  r.x = std::min(scaled(t.x), s.width - 1);
  r.y = std::min(scaled(t.y), s.height - 1);
  r.width = std::min(std::max(1u, scaled(t.width)), s.width - r.x);
  r.height = std::min(std::max(1u, scaled(t.height)), s.height - r.y);
  return r;
}

PreviewCanvas::PreviewCanvas(const WallConfig& wall, std::uint32_t preview_width)
    : wall_(&wall), size_(preview_size(wall, preview_width)), image_(size_.width, size_.height),
      node_frames_(wall.nodes.size(), 0) {
  for (std::size_t i = 3; i < image_.pixels.size(); i += 4) image_.pixels[i] = 255;
}

void PreviewCanvas::set_width(std::uint32_t preview_width) {
  const PreviewSize next = preview_size(*wall_, preview_width);
  if (next.width == size_.width && next.height == size_.height) return;
  image_ = resized(image_, next.width, next.height);
  size_ = next;
  dirty_ = true;
}

Status PreviewCanvas::add(const protocol::TileImage& tile) {
  std::size_t node = wall_->nodes.size();
  for (std::size_t i = 0; i < wall_->nodes.size(); ++i) {
    if (wall_->nodes[i].id == tile.node) node = i;
  }
  if (node == wall_->nodes.size()) return make_error("tile image from unknown node '" + tile.node + "'");
  ImageRGBA8 decoded;
  if (tile.encoding == protocol::ImageEncoding::PngBase64) {
    auto png = decode_png(tile.data, "tile image of " + tile.node, std::uint64_t{tile.width} * tile.height);
    if (!png) return png.error();
    decoded = std::move(png).value();
  } else {
    if (tile.data.size() != std::size_t{tile.width} * tile.height * 4) {
      return make_error("tile image of " + tile.node + ": RGBA8 data of the wrong size");
    }
    decoded.width = tile.width;
    decoded.height = tile.height;
    decoded.pixels = tile.data;
  }
  if (decoded.width == 0 || decoded.height == 0) return make_error("tile image of " + tile.node + ": empty");
  const PixelRect place = tile_in_preview(*wall_, node, size_.width);
  if (decoded.width != place.width || decoded.height != place.height) {
    decoded = resized(decoded, place.width, place.height);
  }
  blit(image_, decoded, place.x, place.y);
  node_frames_[node] = std::max(node_frames_[node], tile.frame_id);
  ++tiles_added_;
  dirty_ = true;
  return ok_status();
}

bool PreviewCanvas::take_dirty() { return std::exchange(dirty_, false); }

}  // namespace voltune::gui
