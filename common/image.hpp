#pragma once
// 8-bit RGBA images, row-major, top row first, and their PNG files (stb).
#include <cstdint>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace voltune {

struct ImageRGBA8 {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<std::uint8_t> pixels;  // width * height * 4 bytes

  ImageRGBA8() = default;
  ImageRGBA8(std::uint32_t w, std::uint32_t h)
      : width(w), height(h), pixels(std::size_t{w} * h * 4, 0) {}
  std::uint8_t* at(std::uint32_t x, std::uint32_t y) {
    return pixels.data() + (std::size_t{y} * width + x) * 4;
  }
  const std::uint8_t* at(std::uint32_t x, std::uint32_t y) const {
    return pixels.data() + (std::size_t{y} * width + x) * 4;
  }
  bool operator==(const ImageRGBA8&) const = default;
};

// Writes an 8-bit RGBA PNG; creates missing parent folders.
Status write_png(const std::string& path, const ImageRGBA8& image);
// Reads any PNG (converted to RGBA).
Result<ImageRGBA8> read_png(const std::string& path);

// PNG in memory (for tile images on the wire).
std::vector<std::uint8_t> encode_png(const ImageRGBA8& image);
// Refuses (before decoding) a PNG whose header declares more than
// `max_pixels` pixels: a small file can claim a huge image.
Result<ImageRGBA8> decode_png(const std::vector<std::uint8_t>& bytes, const std::string& what,
                              std::uint64_t max_pixels = std::uint64_t{1} << 26);

// Resampled to width x height (area-averaging when shrinking); both >= 1.
ImageRGBA8 resized(const ImageRGBA8& image, std::uint32_t width, std::uint32_t height);

// Adds `src` onto `dst` at (x, y), saturating at 255 (RGB; alpha set to 255):
// how the light of overlapping projectors adds up on the wall.
void add_onto(ImageRGBA8& dst, const ImageRGBA8& src, std::uint32_t x, std::uint32_t y);

// Copies `src` into `dst` with its top-left corner at (x, y); the caller
// guarantees it fits.
void blit(ImageRGBA8& dst, const ImageRGBA8& src, std::uint32_t x, std::uint32_t y);

}  // namespace voltune
