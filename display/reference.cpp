#include "display/reference.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "common/atomic_file.hpp"
#include "common/strict_json.hpp"

namespace voltune {

namespace {

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

Result<FrameResult> render_in_bands(RayCaster& caster, const Camera& camera, const TileView& view,
                                    const RenderParams& params, std::uint32_t band_rows,
                                    const ProgressFn& progress) {
  band_rows = std::max(band_rows, 1u);
  FrameResult whole;
  whole.image = ImageRGBA8(view.tile.width, view.tile.height);
  GpuCounters sum;
  bool have_counters = true;
  double time_ms = 0.0;
  for (std::uint32_t y = 0; y < view.tile.height; y += band_rows) {
    TileView band = view;
    band.tile.y = view.tile.y + y;
    band.tile.height = std::min(band_rows, view.tile.height - y);
    auto r = caster.render(camera, band, params);
    if (!r) return r.error();
    blit(whole.image, r->image, 0, y);
    if (r->counters) {
      sum.rays += r->counters->rays;
      sum.samples += r->counters->samples;
      sum.non_empty += r->counters->non_empty;
      sum.ert_rays += r->counters->ert_rays;
      sum.td += r->counters->td;
      sum.iterations += r->counters->iterations;
    } else {
      have_counters = false;
    }
    time_ms += r->timings.time_ms.value_or(0.0);
    whole.variant = r->variant;
    whole.timings.frame_ms += r->timings.frame_ms;
    if (progress) progress(static_cast<double>(y + band.tile.height) / view.tile.height);
  }
  whole.timings.time_ms = time_ms;
  if (have_counters) whole.counters = sum;
  whole.grid = low_res_grid(view, params.image_factor);
  return whole;
}

std::string default_reference_cache() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg != nullptr && xdg[0] == '/') return std::string(xdg) + "/voltune/reference";
  const char* home = std::getenv("HOME");
  if (home != nullptr && home[0] == '/') return std::string(home) + "/.cache/voltune/reference";
  return "none";
}

ReferenceCache::ReferenceCache(std::string disk_dir) : disk_dir_(std::move(disk_dir)) {}

std::string ReferenceCache::key_of(const RayCaster& caster, const TransferFunction& tf, const Camera& camera,
                                   const TileView& view, const RenderParams& reference_params) {
  const nlohmann::json key = {{"device", caster.device().info().name},
                              {"volume", hex64(caster.volume_fingerprint())},
                              {"tf", tf.to_json()},
                              {"camera", camera.to_json()},
                              {"wall", {view.wall_width, view.wall_height}},
                              {"tile", {view.tile.x, view.tile.y, view.tile.width, view.tile.height}},
                              {"params", reference_params.to_json()}};
  return hex64(fnv1a(key.dump()));
}

std::optional<Reference> ReferenceCache::find(const std::string& key, const TileView& view) {
  if (auto it = memory_.find(key); it != memory_.end()) {
    Reference r = it->second;
    r.from_cache = true;
    return r;
  }
  if (disk_dir_.empty()) return std::nullopt;
  const std::filesystem::path png = std::filesystem::path(disk_dir_) / (key + ".png");
  const std::filesystem::path meta = std::filesystem::path(disk_dir_) / (key + ".json");
  if (!std::filesystem::exists(png) || !std::filesystem::exists(meta)) return std::nullopt;
  auto image = read_png(png.string());
  const auto parsed = read_json_file(meta.string());
  const nlohmann::json j = parsed ? *parsed : nlohmann::json();
  // An entry without the TF it was rendered with predates that field: the
  // records could not say which TF their quality is against, so it is
  // rendered again, like a damaged one.
  if (!image || !j.is_object() || !j.contains("render_ms") || !j["render_ms"].is_number() ||
      !j.contains("tf") || !j["tf"].is_string() || image->width != view.tile.width ||
      image->height != view.tile.height) {
    return std::nullopt;  // a damaged entry is rendered again and overwritten
  }
  Reference r{std::move(image).value(), j["render_ms"].get<double>(), key, j["tf"].get<std::string>(), true};
  memory_[key] = r;
  return r;
}

void ReferenceCache::put(const Reference& reference) {
  if (!disk_dir_.empty()) {
    const std::filesystem::path png = std::filesystem::path(disk_dir_) / (reference.key + ".png");
    const std::filesystem::path meta = std::filesystem::path(disk_dir_) / (reference.key + ".json");
    std::error_code ec;
    std::filesystem::create_directories(disk_dir_, ec);
    // The cache is shared by every run of this user: a reader never sees a
    // half-written file (a temporary name, then a rename).
    const std::string partial = png.string() + ".partial-" + std::to_string(::getpid());
    if (write_png(partial, reference.image)) {
      std::filesystem::rename(partial, png, ec);
      if (ec) std::filesystem::remove(partial, ec);
      const nlohmann::json m{{"render_ms", reference.render_ms}, {"key", reference.key}, {"tf", reference.tf}};
      (void)write_file_atomically(meta.string(), m.dump() + "\n");
    }
  }
  Reference stored = reference;
  stored.from_cache = false;
  memory_[reference.key] = std::move(stored);
}

Result<Reference> ReferenceCache::get(RayCaster& caster, const TransferFunction& tf, const Camera& camera,
                                      const TileView& view, const RenderParams& reference_params,
                                      const ProgressFn& progress) {
  const std::string key = key_of(caster, tf, camera, view, reference_params);
  if (auto cached = find(key, view)) return *cached;
  const auto start = std::chrono::steady_clock::now();
  // About 20 progress steps, bands of at least 16 rows.
  const std::uint32_t band_rows = std::max(16u, (view.tile.height + 19) / 20);
  auto frame = render_in_bands(caster, camera, view, reference_params, band_rows, progress);
  if (!frame) return frame.error();
  Reference r{std::move(frame->image),
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count(), key,
              tf_fingerprint_hex(tf), false};
  put(r);
  return r;
}

}  // namespace voltune
