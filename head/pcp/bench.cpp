// How long the head's parallel-coordinates model takes per redraw: 5 nodes x
// 20 frames x 12 visible axes (the target is well under 1 ms). Prints figures;
// asserts nothing. Usage: voltune-pcp-bench [nodes] [frames] [iterations]
// At scale (issue 16.2): voltune-pcp-bench density [rows] [nodes] [iterations]
// times what a new wall frame and a brush cost in density mode over a
// synthetic session of `rows` rows (default 1e5 of 100 nodes).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "head/pcp/density.hpp"
#include "head/pcp/model.hpp"
#include "head/pcp/plot_summary.hpp"
#include "head/pcp/synthetic.hpp"

using namespace voltune;
using namespace voltune::pcp;
using Clock = std::chrono::steady_clock;

namespace {

MetricRecord record(std::size_t node, std::uint64_t frame) {
  MetricRecord r;
  r.node = "node" + std::to_string(node);
  r.frame_id = frame;
  const double f = static_cast<double>(frame), n = static_cast<double>(node);
  r.params.sample_dist = 0.25 + 0.05 * static_cast<double>(frame % 7);
  r.params.image_factor = 1.0 + static_cast<double>(frame % 3);
  r.params.ert = frame % 2 == 0;
  r.view.tile = {0, 0, 2400, 4096};
  r.time_ms = 5.0 + n + std::sin(f);
  r.frame_ms = 8.0 + n;
  r.util = 60.0 + n;
  r.util_source = "cpu";
  r.rays = 1000000 + frame;
  r.ert_rays = 400000 + frame;
  r.ert_percent = 40.0;
  r.samples = 100000000 + frame * 1000;
  r.non_empty = 50000000;
  r.td = 2000000 + node;
  r.iterations = 120000000;
  r.psnr = frame % 5 == 0 ? std::numeric_limits<double>::infinity() : 35.0 + n;
  r.mssim = 0.98;
  r.ssim = 0.97;
  return r;
}

struct Stats {
  double median_us, p99_us, mean_us;
};

template <class F>
Stats measure(int iterations, F f) {
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(iterations));
  for (int i = 0; i < iterations; ++i) {
    const auto t0 = Clock::now();
    f(i);
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  std::sort(us.begin(), us.end());
  double sum = 0.0;
  for (double u : us) sum += u;
  return {us[us.size() / 2], us[std::min(us.size() - 1, us.size() * 99 / 100)], sum / static_cast<double>(us.size())};
}

void print(const char* what, const Stats& s) {
  std::printf("%-50s median %8.2f us   p99 %8.2f us   mean %8.2f us\n", what, s.median_us, s.p99_us, s.mean_us);
}

}  // namespace

int density_bench(std::size_t rows, std::size_t nodes, int iterations) {
  SyntheticSpec spec;
  spec.nodes = nodes;
  PcpModel model;
  model.set_history_frames((rows + nodes - 1) / nodes);
  for_each_session_record(spec, rows, {}, [&](const MetricRecord& r) { model.add(r); });
  const SyntheticLayout layout = synthetic_layout(spec);
  std::printf("voltune-pcp-bench density: %zu rows (%zu nodes), %zu visible axes, %d iterations\n",
              model.lines().size(), nodes, model.visible_axes().size(), iterations);
  DensityModel density;
  PlotSummary summary;
  density.update(model);
  summary.update(model, {});
  std::uint64_t next = 1'000'000;
  volatile std::size_t sink = 0;
  print("a wall frame's records into the model", measure(iterations, [&](int) {
          for (std::size_t n = 0; n < nodes; ++n) model.add(synthetic_record(spec, layout, n, next, {}));
          ++next;
        }));
  print("  + lines() and ranges", measure(iterations, [&](int) {
          for (std::size_t n = 0; n < nodes; ++n) model.add(synthetic_record(spec, layout, n, next, {}));
          ++next;
          sink = sink + model.lines().size() + static_cast<std::size_t>(model.range(AxisId::TimeMs).max);
        }));
  print("  + density re-binned", measure(iterations, [&](int) {
          for (std::size_t n = 0; n < nodes; ++n) model.add(synthetic_record(spec, layout, n, next, {}));
          ++next;
          density.update(model);
          sink = sink + density.rows();
        }));
  print("  + outliers and bands (the whole refresh)", measure(iterations, [&](int) {
          for (std::size_t n = 0; n < nodes; ++n) model.add(synthetic_record(spec, layout, n, next, {}));
          ++next;
          density.update(model);
          summary.update(model, {});
          sink = sink + density.rows() + summary.outliers().outliers.size();
        }));
  print("density unchanged (a GUI frame without news)", measure(iterations, [&](int) { sink = sink + density.update(model); }));
  print("brush update (new brush, selection recounted)", measure(iterations, [&](int i) {
          model.clear_brushes();
          model.add_brush(AxisId::TimeMs, {5.0 + (i % 7), 60.0});
          density.update(model);
          sink = sink + density.selected_rows();
        }));
  std::printf("selected rows at the last brush: %zu of %zu\n", density.selected_rows(), density.rows());
  return 0;
}

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "density") {
    return density_bench(argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 100000,
                         argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 100, argc > 4 ? std::atoi(argv[4]) : 20);
  }
  const std::size_t nodes = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 5;
  const std::size_t frames = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 20;
  const int iterations = argc > 3 ? std::atoi(argv[3]) : 5000;

  PcpModel model;
  model.set_history_frames(frames);
  std::uint64_t next = 0;
  for (; next < frames; ++next)
    for (std::size_t n = 0; n < nodes; ++n) model.add(record(n, next));
  (void)model.set_scale(AxisId::Samples, Scale::Log);
  model.add_brush(AxisId::TimeMs, {0.0, 7.5});
  model.add_brush(AxisId::Psnr, {36.0, std::numeric_limits<double>::infinity()});

  std::printf("voltune-pcp-bench: %zu nodes x %zu frames x %zu visible axes, %d iterations\n", nodes, frames,
              model.visible_axes().size(), iterations);
  volatile std::size_t sink = 0;
  print("layout() (lines cached)", measure(iterations, [&](int) { sink = sink + model.layout(1920, 400).size(); }));
  std::vector<PolylineGeometry> reused;
  print("layout_into() reusing the vector", measure(iterations, [&](int) {
          model.layout_into(reused, 1920, 400);
          sink = sink + reused.size();
        }));
  print("axes_layout() (ticks)", measure(iterations, [&](int) { sink = sink + model.axes_layout(1920, 400).size(); }));
  print("add a frame of every node + layout_into() + axes", measure(iterations, [&](int) {
          for (std::size_t n = 0; n < nodes; ++n) model.add(record(n, next));
          ++next;
          model.layout_into(reused, 1920, 400);
          sink = sink + reused.size() + model.axes_layout(1920, 400).size();
        }));
  model.set_aggregation(Aggregation::Global);
  print("global: add a frame + layout_into() + axes", measure(iterations, [&](int) {
          for (std::size_t n = 0; n < nodes; ++n) model.add(record(n, next));
          ++next;
          model.layout_into(reused, 1920, 400);
          sink = sink + reused.size() + model.axes_layout(1920, 400).size();
        }));
  print("selected_frames()", measure(iterations, [&](int) { sink = sink + model.selected_frames().size(); }));
  return 0;
}
