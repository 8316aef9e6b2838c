// The oracle over whole tiles: the low-resolution grid, the upscale and the
// 8-bit conversion (see oracle.hpp).
#include <algorithm>
#include <cmath>
#include <thread>

#include "tests/oracle/oracle.hpp"

namespace voltune::oracle {

OracleLowRes march_grid(const Volume& volume, const TransferFunction& tf, const Camera& camera, const TileView& view,
                        const RenderParams& params, const OracleOptions& options) {
  OracleLowRes out;
  out.grid = low_res_grid(view, params.image_factor);
  const LowResGrid& g = out.grid;
  const TransferLookup lookup(tf, options, params.preintegrated ? params.sample_dist : 0.0);
  const std::size_t count = std::size_t{g.width} * g.height;
  out.samples.assign(count, glm::dvec4(0.0));
  std::vector<OracleRay> rays(count);

  const auto row = [&](std::uint32_t j) {
    for (std::uint32_t i = 0; i < g.width; ++i) {
      const Ray ray = lowres_ray(camera, view.wall_width, view.wall_height, params.image_factor, g.origin_x + i,
                                 g.origin_y + j);
      rays[std::size_t{j} * g.width + i] = march(volume, lookup, ray, params, options.optimisations);
    }
  };
  unsigned threads = options.threads != 0 ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  threads = std::min<unsigned>(threads, std::max<std::uint32_t>(g.height, 1));
  if (threads <= 1) {
    for (std::uint32_t j = 0; j < g.height; ++j) row(j);
  } else {
    // Interleaved rows; each ray is written by exactly one thread.
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t) {
      pool.emplace_back([&, t] {
        for (std::uint32_t j = t; j < g.height; j += threads) row(j);
      });
    }
    for (auto& th : pool) th.join();
  }

  for (std::size_t k = 0; k < count; ++k) {
    const OracleRay& r = rays[k];
    out.samples[k] = glm::dvec4(r.final_colour, r.acc.opacity);
    OracleStats& s = out.stats;
    ++s.lowres_samples;
    if (r.entered) {
      ++s.rays;
      s.samples += r.samples;
      s.non_empty += r.non_empty;
      s.iterations += r.iterations;
      if (r.terminated) ++s.ert_rays;
    }
    // A composited sample whose opacity is this close to the threshold may
    // stop (or not) on the GPU: float32 accumulation, a few eps per sample.
    if (r.entered && options.optimisations.ert_threshold &&
        r.ert_margin <= 1e-7 * (16.0 + 4.0 * static_cast<double>(r.non_empty))) {
      ++s.ert_ambiguous_rays;
    }
    if (r.count_ambiguous()) ++s.ambiguous_rays;
    if (r.enter_ambiguous) ++s.enter_ambiguous_rays;
  }
  return out;
}

OracleImage upscale(const OracleLowRes& lowres, const TileView& view, double image_factor) {
  const LowResGrid& g = lowres.grid;
  OracleImage img;
  img.width = view.tile.width;
  img.height = view.tile.height;
  img.stats = lowres.stats;
  img.grid = g;
  const std::size_t pixels = std::size_t{img.width} * img.height;
  img.colour.assign(pixels, glm::dvec3(0.0));
  img.opacity.assign(pixels, 0.0);

  // Global sample (kx, ky) of the wall grid, clamped to the rendered range.
  const auto fetch = [&](std::uint32_t kx, std::uint32_t ky) {
    const std::uint32_t x = std::clamp(kx, g.origin_x, g.origin_x + g.width - 1) - g.origin_x;
    const std::uint32_t y = std::clamp(ky, g.origin_y, g.origin_y + g.height - 1) - g.origin_y;
    return lowres.samples[std::size_t{y} * g.width + x];
  };
  const auto axis = [image_factor](double wall, std::uint32_t grid, std::uint32_t& k0, std::uint32_t& k1, double& w) {
    const double last = static_cast<double>(grid) - 1.0;
    const double u = std::clamp(wall / image_factor - 0.5, 0.0, last);
    const double base = std::floor(u);
    k0 = static_cast<std::uint32_t>(base);
    k1 = std::min(k0 + 1, grid - 1);
    w = u - base;
  };
  for (std::uint32_t j = 0; j < img.height; ++j) {
    std::uint32_t y0 = 0, y1 = 0;
    double wy = 0.0;
    axis(static_cast<double>(view.tile.y + j) + 0.5, g.grid_height, y0, y1, wy);
    for (std::uint32_t i = 0; i < img.width; ++i) {
      std::uint32_t x0 = 0, x1 = 0;
      double wx = 0.0;
      axis(static_cast<double>(view.tile.x + i) + 0.5, g.grid_width, x0, x1, wx);
      const glm::dvec4 top = fetch(x0, y0) + (fetch(x1, y0) - fetch(x0, y0)) * wx;
      const glm::dvec4 bottom = fetch(x0, y1) + (fetch(x1, y1) - fetch(x0, y1)) * wx;
      const glm::dvec4 c = top + (bottom - top) * wy;
      const std::size_t p = std::size_t{j} * img.width + i;
      img.colour[p] = glm::dvec3(c);
      img.opacity[p] = c.a;
    }
  }
  return img;
}

OracleImage render_oracle(const Volume& volume, const TransferFunction& tf, const Camera& camera,
                          const TileView& view, const RenderParams& params, const OracleOptions& options) {
  return upscale(march_grid(volume, tf, camera, view, params, options), view, params.image_factor);
}

std::uint8_t to_unorm8(double c) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(c, 0.0, 1.0) * 255.0));
}

ImageRGBA8 to_rgba8(const OracleImage& image) {
  ImageRGBA8 out(image.width, image.height);
  for (std::size_t p = 0; p < image.colour.size(); ++p) {
    for (int c = 0; c < 3; ++c) out.pixels[p * 4 + static_cast<std::size_t>(c)] = to_unorm8(image.colour[p][c]);
    out.pixels[p * 4 + 3] = 255;
  }
  return out;
}

}  // namespace voltune::oracle
