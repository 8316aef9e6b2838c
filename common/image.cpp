#include "common/image.hpp"

#include "common/atomic_file.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <filesystem>

#include <stb_image.h>
#include <stb_image_resize.h>
#include <stb_image_write.h>

namespace voltune {

Status write_png(const std::string& path, const ImageRGBA8& image) {
  if (image.width == 0 || image.height == 0) {
    return make_error("cannot write empty image to '" + path + "'");
  }
  // Encoded in memory, then written whole (common/atomic_file.hpp): a full
  // disk leaves no 0-byte or half PNG behind.
  std::string bytes;
  const auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<std::size_t>(size));
  };
  const int ok = stbi_write_png_to_func(append, &bytes, static_cast<int>(image.width), static_cast<int>(image.height),
                                        4, image.pixels.data(), static_cast<int>(image.width * 4));
  if (ok == 0) return make_error("could not encode PNG '" + path + "'");
  return write_file_atomically(path, bytes);
}

Result<ImageRGBA8> read_png(const std::string& path) {
  int w = 0, h = 0, channels = 0;
  stbi_uc* data = stbi_load(path.c_str(), &w, &h, &channels, 4);
  if (data == nullptr) {
    return make_error("could not read image '" + path + "': " + stbi_failure_reason());
  }
  ImageRGBA8 image(static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h));
  std::memcpy(image.pixels.data(), data, image.pixels.size());
  stbi_image_free(data);
  return image;
}

std::vector<std::uint8_t> encode_png(const ImageRGBA8& image) {
  std::vector<std::uint8_t> bytes;
  stbi_write_png_to_func(
      [](void* context, void* data, int size) {
        auto* out = static_cast<std::vector<std::uint8_t>*>(context);
        const auto* p = static_cast<const std::uint8_t*>(data);
        out->insert(out->end(), p, p + size);
      },
      &bytes, static_cast<int>(image.width), static_cast<int>(image.height), 4, image.pixels.data(),
      static_cast<int>(image.width * 4));
  return bytes;
}

Result<ImageRGBA8> decode_png(const std::vector<std::uint8_t>& bytes, const std::string& what,
                              std::uint64_t max_pixels) {
  int w = 0, h = 0, channels = 0;
  if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    return make_error(what + ": PNG file too large");
  }
  if (stbi_info_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &h, &channels) == 0) {
    return make_error(what + ": not a PNG image: " + stbi_failure_reason());
  }
  if (static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h) > max_pixels) {
    return make_error(what + ": the PNG declares " + std::to_string(w) + "x" + std::to_string(h) +
                      " pixels, more than the " + std::to_string(max_pixels) + " expected");
  }
  stbi_uc* data = stbi_load_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &h, &channels, 4);
  if (data == nullptr) return make_error(what + ": not a PNG image: " + stbi_failure_reason());
  ImageRGBA8 image(static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h));
  std::memcpy(image.pixels.data(), data, image.pixels.size());
  stbi_image_free(data);
  return image;
}

ImageRGBA8 resized(const ImageRGBA8& image, std::uint32_t width, std::uint32_t height) {
  assert(width >= 1 && height >= 1);
  ImageRGBA8 out(width, height);
  stbir_resize_uint8(image.pixels.data(), static_cast<int>(image.width), static_cast<int>(image.height), 0,
                     out.pixels.data(), static_cast<int>(width), static_cast<int>(height), 0, 4);
  return out;
}

void add_onto(ImageRGBA8& dst, const ImageRGBA8& src, std::uint32_t x, std::uint32_t y) {
  assert(x + src.width <= dst.width && y + src.height <= dst.height);
  for (std::uint32_t row = 0; row < src.height; ++row) {
    std::uint8_t* d = dst.at(x, y + row);
    const std::uint8_t* s = src.at(0, row);
    for (std::uint32_t i = 0; i < src.width; ++i, d += 4, s += 4) {
      for (int c = 0; c < 3; ++c) d[c] = static_cast<std::uint8_t>(std::min(255, int{d[c]} + int{s[c]}));
      d[3] = 255;
    }
  }
}

void blit(ImageRGBA8& dst, const ImageRGBA8& src, std::uint32_t x, std::uint32_t y) {
  assert(x + src.width <= dst.width && y + src.height <= dst.height);
  for (std::uint32_t row = 0; row < src.height; ++row) {
    std::memcpy(dst.at(x, y + row), src.at(0, row), std::size_t{src.width} * 4);
  }
}

}  // namespace voltune
