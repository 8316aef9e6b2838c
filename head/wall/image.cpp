#include "head/wall/image.hpp"

namespace voltune {

Status WallImage::add(const WallConfig& wall, const protocol::TileImage& tile) {
  auto index = find_node(wall, tile.node);
  if (!index) return index.error();
  const PixelRect& rect = wall.nodes[*index].tile;
  complete_for_ = wall.nodes.size();
  ImageRGBA8 pixels;
  if (tile.encoding == protocol::ImageEncoding::PngBase64) {
    auto decoded = decode_png(tile.data, "tile image of " + tile.node, std::uint64_t{tile.width} * tile.height);
    if (!decoded) return decoded.error();
    pixels = std::move(decoded).value();
  } else {
    pixels = ImageRGBA8(tile.width, tile.height);
    if (tile.data.size() != pixels.pixels.size()) return make_error("tile image of " + tile.node + ": wrong size");
    pixels.pixels = tile.data;
  }
  if (pixels.width != rect.width || pixels.height != rect.height) {
    return make_error("tile image of " + tile.node + " is " + std::to_string(pixels.width) + "x" +
                      std::to_string(pixels.height) + ", its tile " + std::to_string(rect.width) + "x" +
                      std::to_string(rect.height));
  }
  if (image_.width == 0) {
    if (std::uint64_t{width_} * height_ > kMaxPixels) {
      return make_error("the wall (" + std::to_string(width_) + "x" + std::to_string(height_) +
                        ") is too large to assemble in memory (more than " + std::to_string(kMaxPixels) + " pixels)");
    }
    image_ = ImageRGBA8(width_, height_);
  }
  blit(image_, pixels, rect.x, rect.y);
  nodes_.insert(tile.node);
  return ok_status();
}

}  // namespace voltune
