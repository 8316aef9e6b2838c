#pragma once
// A reference rendered in the background, one band of rows at a time, by a
// daemon between its frames: after a TF edit the quality metrics need the new
// TF's reference, and rendering it at once would stall the wall for seconds.
// The caller renders a band only while no frame is being rendered, so a band
// never runs beside a timed frame; a band's rows are sized to take about
// `target_ms`, which bounds how long it can delay the next frame. The bands
// together equal the tile rendered at once (render_in_bands).
#include <cstdint>
#include <string>

#include "common/camera.hpp"
#include "common/image.hpp"
#include "common/render_params.hpp"
#include "common/result.hpp"
#include "display/raycaster.hpp"
#include "display/reference.hpp"

namespace voltune {

class BackgroundReference {
 public:
  // The reference under `key` (ReferenceCache::key_of) of the caster's
  // current scene, whose transfer function has fingerprint `tf`.
  BackgroundReference(std::string key, std::string tf, Camera camera, TileView view, RenderParams params);

  const std::string& key() const { return key_; }
  bool done() const { return next_row_ >= view_.tile.height; }
  std::uint32_t bands() const { return bands_; }
  double fraction_done() const;
  // The whole reference's render time as the bands so far predict it (0 before the first).
  double estimated_total_ms() const { return ms_per_row_ * view_.tile.height; }

  // Renders the next band with `caster` (its volume and TF must still be
  // this reference's scene), sized from the last band's time per row to take
  // about `target_ms`.
  Status render_band(RayCaster& caster, double target_ms);

  // Once done(): the reference; render_ms is the time its bands took together.
  Reference finish() &&;

 private:
  std::string key_, tf_;
  Camera camera_;
  TileView view_;
  RenderParams params_;
  ImageRGBA8 image_;
  std::uint32_t next_row_ = 0;
  std::uint32_t bands_ = 0;
  double ms_per_row_ = 0.0;  // of the last band; 0 before the first
  double render_ms_ = 0.0;
};

}  // namespace voltune
