// What the plot on the wall costs (issue 16): the head's overlay of N nodes x
// F frames at the paper's 1760x1000, its message size, the time to build and
// encode it on the head, and the time a node takes to draw it over a
// 2400x4096 tile (the reference projector). Prints figures; asserts nothing.
// Usage: voltune-overlay-bench [nodes] [frames] [repeats]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "common/overlay_raster.hpp"
#include "common/protocol.hpp"
#include "head/pcp/overlay_geometry.hpp"

using namespace voltune;
using Clock = std::chrono::steady_clock;

namespace {

MetricRecord frame_record(std::size_t node, std::uint64_t frame) {
  MetricRecord r;
  r.node = "node" + std::to_string(node);
  r.frame_id = frame;
  const double f = static_cast<double>(frame), n = static_cast<double>(node);
  r.params.sample_dist = 0.5 + 0.25 * static_cast<double>(frame % 5);
  r.params.image_factor = 1.0 + static_cast<double>(frame % 2);
  r.view.tile = {0, 0, 2400, 4096};
  r.time_ms = 40.0 + 3.0 * n + 5.0 * std::sin(f);
  r.frame_ms = *r.time_ms + 6.0;
  r.util = 70.0 + n;
  r.util_source = "cpu";
  r.rays = 9830400;
  r.ert_rays = 3000000 + frame * 1000;
  r.ert_percent = 30.0 + n;
  r.samples = 200000000 + frame * 100000;
  r.non_empty = 90000000 + node * 100000;
  r.td = 4000000 + node * 1000;
  r.iterations = 250000000;
  r.psnr = 38.0 + std::cos(f);
  r.mssim = 0.99;
  r.ssim = 0.98;
  return r;
}

template <class F>
double median_ms(int repeats, F f) {
  std::vector<double> ms;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = Clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t nodes = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 5;
  const std::size_t frames = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 20;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 7;
  if (nodes == 0 || frames == 0 || repeats <= 0) {
    std::fprintf(stderr, "voltune-overlay-bench: nodes, frames and repeats must be positive\n");
    return 2;
  }
  pcp::PcpModel model;
  model.set_history_frames(frames);
  for (std::uint64_t f = 1; f <= frames; ++f) {
    for (std::size_t n = 0; n < nodes; ++n) model.add(frame_record(n, f));
  }
  pcp::OverlayPlacement place;  // the paper's 1760x1000 at (0, 0)
  PlotOverlay overlay;
  const double build = median_ms(repeats, [&] { overlay = pcp::make_plot_overlay(model, place); });
  std::string bytes;
  const double encode = median_ms(repeats, [&] { bytes = protocol::encode({1, protocol::Overlay{"s", 1, overlay}}); });
  const double parse = median_ms(repeats, [&] {
    if (auto r = protocol::parse_message(bytes, "bench", protocol::Channel::Events); !r) {
      std::fprintf(stderr, "voltune-overlay-bench: %s\n", r.error().message.c_str());
      std::exit(1);
    }
  });
  std::vector<std::uint8_t> tile(std::size_t{2400} * 4096 * 4, 40);
  OverlayDrawStats stats;
  const double draw = median_ms(repeats, [&] { stats = composite_overlay(overlay, 0, 0, tile.data(), 2400, 4096); });
  std::size_t points = 0;
  for (const auto& l : overlay.lines) points += l.points.size();
  std::printf("# voltune-overlay-bench: %zu nodes x %zu frames, plot %ux%u on a 2400x4096 tile, medians of %d\n",
              nodes, frames, place.width, place.height, repeats);
  std::printf("lines %zu (points %zu), labels %zu\n", overlay.lines.size(), points, overlay.texts.size());
  std::printf("message %zu bytes (limit %zu)\n", bytes.size(), protocol::kMaxMessageBytes);
  std::printf("head: build %.3f ms, encode %.3f ms; node: parse %.3f ms, draw %.3f ms (%zu pixel writes)\n", build,
              encode, parse, draw, stats.pixels_blended);
  return bytes.size() <= protocol::kMaxMessageBytes ? 0 : 1;
}
