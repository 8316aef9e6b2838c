#include "head/pcp/colour.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace voltune::pcp {

namespace {

constexpr Rgba hex(unsigned rgb) {
  return {static_cast<float>((rgb >> 16) & 0xffu) / 255.0f, static_cast<float>((rgb >> 8) & 0xffu) / 255.0f,
          static_cast<float>(rgb & 0xffu) / 255.0f, 1.0f};
}

constexpr std::array<Rgba, 10> kPalette{hex(0x4e79a7), hex(0xf28e2b), hex(0xe15759), hex(0x76b7b2),
                                        hex(0x59a14f), hex(0xedc948), hex(0xb07aa1), hex(0xff9da7),
                                        hex(0x9c755f), hex(0xbab0ac)};

// Dark blue -> teal -> green -> yellow; luma 0.11, 0.43, 0.66, 0.87.
constexpr std::array<Rgba, 4> kRamp{Rgba{0.05f, 0.10f, 0.40f, 1.0f}, Rgba{0.13f, 0.50f, 0.55f, 1.0f},
                                    Rgba{0.45f, 0.75f, 0.35f, 1.0f}, Rgba{0.99f, 0.91f, 0.15f, 1.0f}};

}  // namespace

std::span<const Rgba> node_palette() { return kPalette; }

Rgba node_colour(std::size_t node_index) { return kPalette[node_index % kPalette.size()]; }

Rgba chronological_colour(double s) {
  if (!(s >= 0.0)) s = 0.0;  // NaN too
  s = std::min(s, 1.0);
  const double x = s * static_cast<double>(kRamp.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(x), kRamp.size() - 2);
  const auto f = static_cast<float>(x - static_cast<double>(i));
  const Rgba& a = kRamp[i];
  const Rgba& b = kRamp[i + 1];
  return {a.r + f * (b.r - a.r), a.g + f * (b.g - a.g), a.b + f * (b.b - a.b), 1.0f};
}

float luma(const Rgba& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

}  // namespace voltune::pcp
