// The parallel-coordinates model as the view sees it: colours, layout
// geometry (axis positions, bands beyond the ends, every line on every
// visible axis) and the cost of a redraw (printed, not asserted).
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <sstream>
#include <vector>

#include "head/pcp/model.hpp"
#include "pcp_test_util.hpp"

using namespace voltune;
using namespace voltune::pcp;
using voltune::pcp::test::kInf;
using voltune::pcp::test::kNaN;
using voltune::pcp::test::record;
using Approx = Catch::Detail::Approx;

TEST_CASE("node palette: at least 8 distinct colours, node i -> palette[i % n]", "[head.pcp]") {
  const auto p = node_palette();
  REQUIRE(p.size() >= 8);
  for (std::size_t i = 0; i < p.size(); ++i) {
    CHECK(p[i].a == 1.0f);
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const float d = std::abs(p[i].r - p[j].r) + std::abs(p[i].g - p[j].g) + std::abs(p[i].b - p[j].b);
      CHECK(d > 0.15f);
    }
  }
  CHECK(node_colour(0) == p[0]);
  CHECK(node_colour(p.size() + 3) == p[3]);
}

TEST_CASE("colour by node is stable and follows the wall's node order", "[head.pcp]") {
  PcpModel m;
  m.set_nodes({"n0", "n1", "n2"});
  m.add(record("n2", 1));  // arrives first, still node 2
  m.add(record("n0", 1));
  auto colours = m.line_colours();
  REQUIRE(colours.size() == 2);
  CHECK(colours[0] == node_colour(0));  // lines: frame 1 node 0, frame 1 node 2
  CHECK(colours[1] == node_colour(2));
  for (std::uint64_t f = 2; f < 30; ++f) m.add(record("n2", f));
  const auto& ls = m.lines();
  colours = m.line_colours();
  for (std::size_t i = 0; i < ls.size(); ++i) CHECK(colours[i] == node_colour(ls[i].node));

  m.set_aggregation(Aggregation::Global);
  for (const auto& c : m.line_colours()) CHECK(c == kWallColour);
}

TEST_CASE("chronological colour: same frame same colour, luminance rising with age rank", "[head.pcp]") {
  PcpModel m;
  m.set_colour_mode(ColourMode::Chronological);
  for (std::uint64_t f : {5u, 1u, 9u, 3u, 7u})
    for (const char* n : {"a", "b"}) m.add(record(n, f));
  const auto& ls = m.lines();
  const auto colours = m.line_colours();
  REQUIRE(colours.size() == 10);
  CHECK(colours.front() == chronological_colour(0.0));  // oldest
  CHECK(colours.back() == chronological_colour(1.0));   // newest
  for (std::size_t i = 1; i < ls.size(); ++i) {
    if (ls[i].frame_id == ls[i - 1].frame_id) CHECK(colours[i] == colours[i - 1]);
    else CHECK(luma(colours[i]) > luma(colours[i - 1]));
  }
  // The ramp itself: dark blue to yellow, monotone in luminance.
  float last = -1.0f;
  for (int k = 0; k <= 100; ++k) {
    const float y = luma(chronological_colour(k / 100.0));
    CHECK(y > last);
    last = y;
  }
  CHECK(chronological_colour(0.0).b > chronological_colour(0.0).r);
  CHECK(chronological_colour(1.0).r > chronological_colour(1.0).b);
  CHECK(chronological_colour(-1.0) == chronological_colour(0.0));
  CHECK(chronological_colour(kNaN) == chronological_colour(0.0));

  PcpModel one;
  one.set_colour_mode(ColourMode::Chronological);
  one.add(record("a", 4));
  CHECK(one.line_colours().at(0) == chronological_colour(1.0));  // a lone frame is the newest
}

TEST_CASE("layout: axes evenly spaced inside the margins", "[head.pcp]") {
  PcpModel m;
  m.add(record("a", 1));
  const Margins mg{40.0f, 60.0f, 20.0f, 30.0f};
  const auto axes = m.axes_layout(1000.0f, 500.0f, mg);
  REQUIRE(axes.size() == 12);
  CHECK(axes.front().x == Approx(40.0f));
  CHECK(axes.back().x == Approx(940.0f));
  for (std::size_t k = 0; k < axes.size(); ++k) {
    CHECK(axes[k].x == Approx(40.0f + 900.0f * static_cast<float>(k) / 11.0f));
    CHECK(axes[k].id == m.visible_axes()[k]);
    // The plot fills [top, height - bottom]; the bands lie beyond the axis ends.
    CHECK(axes[k].y_pos_infinite >= 20.0f - 1e-3f);
    CHECK(axes[k].y_missing <= 470.0f + 1e-3f);
    CHECK(axes[k].y_top < axes[k].y_bottom);
  }
  const AxisGeometry& a = axes[0];
  CHECK(a.y_pos_infinite < a.y_above);
  CHECK(a.y_above < a.y_top);
  CHECK(a.y_bottom < a.y_below);
  CHECK(a.y_below < a.y_neg_infinite);
  CHECK(a.y_neg_infinite < a.y_missing);
  CHECK(a.band_height > 0.0f);
  CHECK(a.label == "node");

  const auto lines = m.layout(1000.0f, 500.0f, mg);
  REQUIRE(lines.size() == 1);
  REQUIRE(lines[0].points.size() == 12);
  for (std::size_t k = 0; k < 12; ++k) CHECK(lines[0].points[k].x == Approx(axes[k].x));

  m.set_visible(AxisId::Node, false);
  for (AxisId id : m.visible_axes())
    if (id != AxisId::TimeMs) m.set_visible(id, false);
  const auto single = m.axes_layout(1000.0f, 500.0f, mg);
  REQUIRE(single.size() == 1);
  CHECK(single[0].x == Approx(490.0f));  // a lone axis in the middle
}

TEST_CASE("layout: every line has a point on every visible axis, bands beyond the ends", "[head.pcp]") {
  PcpModel m;
  REQUIRE(m.set_fixed_range(AxisId::TimeMs, 0.0, 20.0));
  REQUIRE(m.set_fixed_range(AxisId::Samples, 10.0, 1e6));
  REQUIRE(m.set_scale(AxisId::Samples, Scale::Log));
  MetricRecord normal = record("a", 1), odd = record("b", 1);
  odd.time_ms = 50.0;        // above the fixed range
  odd.samples = 0;           // non-positive on a log axis
  odd.psnr = kInf;           // identical to the reference
  odd.mssim.reset();         // absent
  odd.ert_percent = kNaN;    // NaN
  m.add(normal);
  m.add(odd);
  const float W = 1200.0f, H = 600.0f;
  const auto lines = m.layout(W, H);
  const auto axes = m.axes_layout(W, H);
  const auto vis = m.visible_axes();
  REQUIRE(lines.size() == 2);
  for (const auto& l : lines) {
    REQUIRE(l.points.size() == vis.size());
    REQUIRE(l.kinds.size() == vis.size());
    for (const auto& p : l.points) {
      CHECK(p.y >= 0.0f);
      CHECK(p.y <= H);
      CHECK(std::isfinite(p.x));
    }
  }
  auto k = [&](AxisId id) { return static_cast<std::size_t>(std::find(vis.begin(), vis.end(), id) - vis.begin()); };
  const PolylineGeometry& n = lines[0];
  const PolylineGeometry& o = lines[1];
  CHECK(n.node == 0);
  CHECK(o.node == 1);
  for (std::size_t i = 0; i < vis.size(); ++i) {
    CHECK(n.kinds[i] == AxisPosition::Inside);
    CHECK(n.points[i].y >= axes[i].y_top - 1e-3f);
    CHECK(n.points[i].y <= axes[i].y_bottom + 1e-3f);
  }
  CHECK(o.kinds[k(AxisId::TimeMs)] == AxisPosition::Above);
  CHECK(o.points[k(AxisId::TimeMs)].y == Approx(axes[k(AxisId::TimeMs)].y_above));
  CHECK(o.points[k(AxisId::TimeMs)].y < axes[k(AxisId::TimeMs)].y_top);
  CHECK(o.kinds[k(AxisId::Samples)] == AxisPosition::Below);
  CHECK(o.points[k(AxisId::Samples)].y > axes[k(AxisId::Samples)].y_bottom);
  CHECK(o.kinds[k(AxisId::Psnr)] == AxisPosition::Infinite);
  CHECK(o.points[k(AxisId::Psnr)].y == Approx(axes[k(AxisId::Psnr)].y_pos_infinite));
  CHECK(o.points[k(AxisId::Psnr)].y < axes[k(AxisId::Psnr)].y_above);
  CHECK(o.kinds[k(AxisId::Mssim)] == AxisPosition::Missing);
  CHECK(o.points[k(AxisId::Mssim)].y == Approx(axes[k(AxisId::Mssim)].y_missing));
  CHECK(o.kinds[k(AxisId::ErtPercent)] == AxisPosition::Missing);

  // Inverted: the +inf band moves below the axis, missing stays lowest.
  m.set_inverted(AxisId::Psnr, true);
  const auto inv = m.layout(W, H);
  const auto inv_axes = m.axes_layout(W, H);
  CHECK(inv[1].points[k(AxisId::Psnr)].y > inv_axes[k(AxisId::Psnr)].y_bottom);
  CHECK(inv[1].points[k(AxisId::Psnr)].y < inv_axes[k(AxisId::Psnr)].y_missing);

  // layout_into() reuses a vector that held something else and gives the same.
  std::vector<PolylineGeometry> reused(5);
  reused[3].points.resize(40);
  m.layout_into(reused, W, H);
  REQUIRE(reused.size() == inv.size());
  for (std::size_t i = 0; i < inv.size(); ++i) {
    CHECK(reused[i].line == inv[i].line);
    CHECK(reused[i].colour == inv[i].colour);
    REQUIRE(reused[i].points.size() == inv[i].points.size());
    for (std::size_t j = 0; j < inv[i].points.size(); ++j) {
      CHECK(reused[i].points[j].x == inv[i].points[j].x);
      CHECK(reused[i].points[j].y == inv[i].points[j].y);
      CHECK(reused[i].kinds[j] == inv[i].kinds[j]);
    }
  }

  // Selected flag follows the brushes.
  m.add_brush(AxisId::TimeMs, {0.0, 20.0});
  const auto brushed = m.layout(W, H);
  CHECK(brushed[0].selected);
  CHECK_FALSE(brushed[1].selected);
  const auto brushed_axes = m.axes_layout(W, H);
  REQUIRE(brushed_axes[k(AxisId::TimeMs)].brush_y.size() == 1);
  CHECK(brushed_axes[k(AxisId::TimeMs)].brush_y[0].first == Approx(brushed_axes[k(AxisId::TimeMs)].y_top));
  CHECK(brushed_axes[k(AxisId::TimeMs)].brush_y[0].second == Approx(brushed_axes[k(AxisId::TimeMs)].y_bottom));
}

TEST_CASE("layout: y follows the axis position, 0 at the bottom end", "[head.pcp]") {
  PcpModel m;
  REQUIRE(m.set_fixed_range(AxisId::TimeMs, 0.0, 10.0));
  MetricRecord r = record("a", 1);
  r.time_ms = 2.5;
  m.add(r);
  const auto vis = m.visible_axes();
  const auto k = static_cast<std::size_t>(std::find(vis.begin(), vis.end(), AxisId::TimeMs) - vis.begin());
  const auto axes = m.axes_layout(800.0f, 400.0f);
  const auto y = m.layout(800.0f, 400.0f)[0].points[k].y;
  const AxisGeometry& a = axes[k];
  CHECK(y == Approx(a.y_bottom + 0.25f * (a.y_top - a.y_bottom)));
  // Ticks lie on the axis, with labels.
  REQUIRE(a.ticks.size() >= 3);
  for (const auto& t : a.ticks) {
    CHECK(t.y <= a.y_bottom + 1e-3f);
    CHECK(t.y >= a.y_top - 1e-3f);
    CHECK_FALSE(t.label.empty());
  }
  CHECK(a.ticks.front().y == Approx(a.y_bottom));  // tick 0
  CHECK(a.ticks.back().y == Approx(a.y_top));      // tick 10
  // A window smaller than its margins gives a degenerate, not an invalid, layout.
  const auto tiny = m.layout(10.0f, 10.0f);
  for (const auto& p : tiny[0].points) {
    CHECK(std::isfinite(p.x));
    CHECK(std::isfinite(p.y));
  }
}

TEST_CASE("redraw cost for 5 nodes x 20 frames x 12 axes (printed, not asserted)", "[head.pcp]") {
  PcpModel m;
  for (std::uint64_t f = 0; f < 20; ++f)
    for (int n = 0; n < 5; ++n) {
      MetricRecord r = record("node" + std::to_string(n), f);
      r.time_ms = 5.0 + n + std::sin(static_cast<double>(f));
      r.psnr = f % 5 == 0 ? kInf : 30.0 + n;
      m.add(r);
    }
  m.add_brush(AxisId::TimeMs, {0.0, 7.0});
  REQUIRE(m.visible_axes().size() == 12);
  REQUIRE(m.lines().size() == 100);
  using Clock = std::chrono::steady_clock;
  constexpr int kRuns = 200;
  std::size_t points = 0;
  const auto t0 = Clock::now();
  for (int i = 0; i < kRuns; ++i) {
    const auto g = m.layout(1920.0f, 400.0f);
    points += g.size() * g[0].points.size();
  }
  const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / kRuns;
  std::vector<PolylineGeometry> reused;
  const auto t1 = Clock::now();
  for (int i = 0; i < kRuns; ++i) {
    m.layout_into(reused, 1920.0f, 400.0f);
    points += reused.size() * reused[0].points.size();
  }
  const double us_reused = std::chrono::duration<double, std::micro>(Clock::now() - t1).count() / kRuns;
  CHECK(points == 2 * static_cast<std::size_t>(kRuns) * 100 * 12);
  std::ostringstream s;
  s << "5 nodes x 20 frames x 12 axes: layout() " << us << " us, layout_into() " << us_reused
    << " us per call (target <= 1000 us; voltune-pcp-bench prints more)";
  WARN(s.str());
}
