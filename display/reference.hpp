#pragma once
// High-quality reference images for the quality metrics: rendered with the
// reference parameters (imageFactor 1, sampleDist 0.5, no ERT/ESS/adaptive
// unless configured otherwise), cached per (device, volume, transfer
// function, camera, tile, parameters) in memory and optionally on disk, with
// the time the render took. A long render is done in bands and reports
// progress; bands of a tile are bit-identical to the tile rendered at once.
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "common/camera.hpp"
#include "common/image.hpp"
#include "common/render_params.hpp"
#include "common/result.hpp"
#include "common/transfer_function.hpp"
#include "display/raycaster.hpp"

namespace voltune {

struct Reference {
  ImageRGBA8 image;
  double render_ms = 0.0;  // time the reference render took (when it was rendered)
  std::string key;         // cache key (hex)
  std::string tf;          // tf_fingerprint() of the TF it was rendered with (16 hex digits)
  bool from_cache = false;
};

// The disk cache when none is named: $XDG_CACHE_HOME/voltune/reference, or
// ~/.cache/voltune/reference; "none" (memory only) without either. Never a
// folder relative to where the command runs, which would fill checkouts.
std::string default_reference_cache();

// fraction done in [0, 1]
using ProgressFn = std::function<void(double)>;

class ReferenceCache {
 public:
  // `disk_dir` empty: memory only.
  explicit ReferenceCache(std::string disk_dir = {});

  // The reference of this view, from memory, disk, or rendered now with
  // `caster` (whose volume and transfer function must be `tf`'s scene).
  Result<Reference> get(RayCaster& caster, const TransferFunction& tf, const Camera& camera,
                        const TileView& view, const RenderParams& reference_params,
                        const ProgressFn& progress = {});

  // The cached reference under `key` (memory, then disk), without rendering.
  std::optional<Reference> find(const std::string& key, const TileView& view);

  // Stores a reference rendered elsewhere (in the background, band by band)
  // under its key, in memory and on disk as get() would.
  void put(const Reference& reference);

  static std::string key_of(const RayCaster& caster, const TransferFunction& tf, const Camera& camera,
                            const TileView& view, const RenderParams& reference_params);

 private:
  std::string disk_dir_;
  std::map<std::string, Reference> memory_;
};

// Renders `view` in horizontal bands of at most `band_rows` rows, calling
// `progress` after each; the result equals a single render of the tile.
Result<FrameResult> render_in_bands(RayCaster& caster, const Camera& camera, const TileView& view,
                                    const RenderParams& params, std::uint32_t band_rows,
                                    const ProgressFn& progress);

}  // namespace voltune
