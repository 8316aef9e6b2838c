#pragma once
// Assembles the wall image from the nodes' full tile images. Tiles are
// unblended and overlapping tiles render the same wall pixels, so they are
// simply painted into place.
#include <cstdint>
#include <set>
#include <string>

#include "common/image.hpp"
#include "common/protocol.hpp"
#include "common/wall_config.hpp"

namespace voltune {

class WallImage {
 public:
  // Walls larger than this are not assembled (add() says so): 268 MB of
  // RGBA8, six times the reference wall.
  static constexpr std::uint64_t kMaxPixels = std::uint64_t{1} << 26;

  // The canvas is allocated with the first tile, not before.
  WallImage(std::uint32_t width, std::uint32_t height) : width_(width), height_(height) {}
  // Places a node's full tile; fails when it does not match the node's tile
  // or the wall exceeds kMaxPixels.
  Status add(const WallConfig& wall, const protocol::TileImage& tile);
  const ImageRGBA8& image() const { return image_; }
  std::size_t tiles_added() const { return nodes_.size(); }
  bool complete() const { return complete_for_ > 0 && nodes_.size() == complete_for_; }

 private:
  std::uint32_t width_, height_;
  ImageRGBA8 image_;
  std::set<std::string> nodes_;
  std::size_t complete_for_ = 0;
};

}  // namespace voltune
