#include "display/background_reference.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace voltune {

namespace {
// The first band, before any time per row is known: small, so it cannot
// delay a frame much on a slow device.
constexpr std::uint32_t kFirstBandRows = 8;
constexpr std::uint32_t kMinBandRows = 1;
}  // namespace

BackgroundReference::BackgroundReference(std::string key, std::string tf, Camera camera, TileView view,
                                         RenderParams params)
    : key_(std::move(key)), tf_(std::move(tf)), camera_(camera), view_(view), params_(std::move(params)),
      image_(view.tile.width, view.tile.height) {}

double BackgroundReference::fraction_done() const {
  return view_.tile.height == 0 ? 1.0 : static_cast<double>(next_row_) / view_.tile.height;
}

Status BackgroundReference::render_band(RayCaster& caster, double target_ms) {
  if (done()) return ok_status();
  std::uint32_t rows = kFirstBandRows;
  if (ms_per_row_ > 0.0) {
    rows = static_cast<std::uint32_t>(std::clamp(std::floor(target_ms / ms_per_row_), 1.0, 1e6));
  }
  rows = std::clamp(rows, kMinBandRows, view_.tile.height - next_row_);
  TileView band = view_;
  band.tile.y = view_.tile.y + next_row_;
  band.tile.height = rows;
  const auto start = std::chrono::steady_clock::now();
  auto r = caster.render(camera_, band, params_);
  if (!r) return r.error();
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  blit(image_, r->image, 0, next_row_);
  next_row_ += rows;
  ++bands_;
  render_ms_ += ms;
  ms_per_row_ = ms / rows;
  return ok_status();
}

Reference BackgroundReference::finish() && {
  Reference r;
  r.image = std::move(image_);
  r.render_ms = render_ms_;
  r.key = key_;
  r.tf = tf_;
  r.from_cache = false;
  return r;
}

}  // namespace voltune
