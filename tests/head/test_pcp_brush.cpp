// Brushing: ranges OR on an axis, AND across axes, the outlier bands, brushes
// given in axis coordinates, and the list of selected frames.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "head/pcp/model.hpp"
#include "pcp_test_util.hpp"

using namespace voltune;
using namespace voltune::pcp;
using voltune::pcp::test::kInf;
using voltune::pcp::test::kNaN;
using voltune::pcp::test::record;
using Approx = Catch::Detail::Approx;

namespace {

// Frames 0..9 of node "a": time_ms = frame, psnr = 30 + frame (+inf on frame 9),
// samples = 10^(frame / 2) rounded.
PcpModel ten_frames() {
  PcpModel m;
  for (std::uint64_t f = 0; f < 10; ++f) {
    MetricRecord r = record("a", f);
    r.time_ms = static_cast<double>(f);
    r.psnr = f == 9 ? kInf : 30.0 + static_cast<double>(f);
    r.samples = static_cast<std::uint64_t>(std::llround(std::pow(10.0, static_cast<double>(f) / 2.0)));
    r.params.sample_dist = 0.1 * static_cast<double>(f + 1);
    r.params.ert = f % 2 == 0;
    m.add(r);
  }
  return m;
}

std::set<std::uint64_t> selected(const PcpModel& m) {
  std::set<std::uint64_t> s;
  for (const auto& l : m.lines())
    if (m.is_selected(l)) s.insert(l.frame_id);
  return s;
}

}  // namespace

TEST_CASE("brush_contains: inclusive bounds, infinities by bound or flag, missing by flag", "[head.pcp]") {
  const Brush b{2.0, 4.0};
  CHECK(brush_contains(b, 2.0));
  CHECK(brush_contains(b, 4.0));
  CHECK_FALSE(brush_contains(b, 4.5));
  CHECK_FALSE(brush_contains(b, kInf));
  CHECK_FALSE(brush_contains(b, kNaN));
  CHECK(brush_contains(Brush{40.0, kInf}, kInf));
  CHECK_FALSE(brush_contains(Brush{40.0, kInf}, -kInf));
  CHECK(brush_contains(Brush{-kInf, 0.0}, -kInf));
  Brush flags{1.0, 0.0, true, true};  // flags only
  CHECK(brush_contains(flags, kInf));
  CHECK(brush_contains(flags, -kInf));
  CHECK(brush_contains(flags, kNaN));
  CHECK_FALSE(brush_contains(flags, 0.5));
  CHECK_FALSE(any_brush_contains({}, 1.0));
}

TEST_CASE("without brushes every line is selected", "[head.pcp]") {
  PcpModel m = ten_frames();
  CHECK_FALSE(m.has_active_brushes());
  CHECK(selected(m).size() == 10);
  CHECK(m.selected_frames().size() == 10);
}

TEST_CASE("a single range selects the lines inside it", "[head.pcp]") {
  PcpModel m = ten_frames();
  m.add_brush(AxisId::TimeMs, {2.0, 4.0});
  CHECK(m.has_active_brushes());
  CHECK(selected(m) == std::set<std::uint64_t>{2, 3, 4});
  REQUIRE(m.remove_brush(AxisId::TimeMs, 0));
  CHECK_FALSE(m.remove_brush(AxisId::TimeMs, 0));
  CHECK(selected(m).size() == 10);
}

TEST_CASE("two ranges on one axis OR", "[head.pcp]") {
  PcpModel m = ten_frames();
  m.add_brush(AxisId::TimeMs, {0.0, 1.0});
  m.add_brush(AxisId::TimeMs, {7.5, 8.5});
  CHECK(selected(m) == std::set<std::uint64_t>{0, 1, 8});
}

TEST_CASE("ranges on two axes AND", "[head.pcp]") {
  PcpModel m = ten_frames();
  m.add_brush(AxisId::TimeMs, {2.0, 6.0});
  m.add_brush(AxisId::Psnr, {34.0, 40.0});  // frames 4..8
  CHECK(selected(m) == std::set<std::uint64_t>{4, 5, 6});
  m.add_brush(param_axis("ert"), {1.0, 1.0});  // even frames
  CHECK(selected(m) == std::set<std::uint64_t>{4, 6});
  m.clear_brushes(param_axis("ert"));
  CHECK(selected(m) == std::set<std::uint64_t>{4, 5, 6});
  m.clear_brushes();
  CHECK_FALSE(m.has_active_brushes());
}

TEST_CASE("brushes on a hidden axis are kept but do not select", "[head.pcp]") {
  PcpModel m = ten_frames();
  m.add_brush(AxisId::TimeMs, {2.0, 4.0});
  m.set_visible(AxisId::TimeMs, false);
  CHECK_FALSE(m.has_active_brushes());
  CHECK(selected(m).size() == 10);
  m.set_visible(AxisId::TimeMs, true);
  CHECK(selected(m).size() == 3);
}

TEST_CASE("brushing the +inf band", "[head.pcp]") {
  PcpModel m = ten_frames();
  SECTION("a range up to +inf holds +inf") {
    m.add_brush(AxisId::Psnr, {37.0, kInf});
    CHECK(selected(m) == std::set<std::uint64_t>{7, 8, 9});
  }
  SECTION("a finite range does not") {
    m.add_brush(AxisId::Psnr, {37.0, 1e300});
    CHECK(selected(m) == std::set<std::uint64_t>{7, 8});
  }
  SECTION("the band alone, by flag") {
    m.add_brush(AxisId::Psnr, {1.0, 0.0, true, false});
    CHECK(selected(m) == std::set<std::uint64_t>{9});
  }
  SECTION("the band alone, dragged over it in axis coordinates") {
    const double band = AxisBands::pos_infinite_t(false);
    m.add_brush_normalised(AxisId::Psnr, band + 0.02, band - 0.02);
    const Brush& b = m.brushes(AxisId::Psnr).at(0);
    CHECK(b.lo == kInf);
    CHECK(b.hi == kInf);
    CHECK(selected(m) == std::set<std::uint64_t>{9});
  }
  SECTION("from inside the axis over its top end into the +inf band") {
    m.add_brush_normalised(AxisId::Psnr, 0.5, AxisBands::pos_infinite_t(false));
    CHECK(m.brushes(AxisId::Psnr).at(0).hi == kInf);
    const auto s = selected(m);
    CHECK(s.count(9) == 1);
    CHECK(s.count(8) == 1);
    CHECK(s.count(0) == 0);
  }
}

TEST_CASE("brushing the missing band", "[head.pcp]") {
  PcpModel m = ten_frames();
  MetricRecord r = record("a", 10);
  r.psnr.reset();
  m.add(r);
  m.add_brush_normalised(AxisId::Psnr, AxisBands::missing_t() - 0.01, AxisBands::missing_t() + 0.01);
  const Brush& b = m.brushes(AxisId::Psnr).at(0);
  CHECK(b.include_missing);
  CHECK(selected(m) == std::set<std::uint64_t>{10});
  m.clear_brushes();
  m.add_brush(AxisId::Psnr, {30.0, 31.0, false, true});
  CHECK(selected(m) == std::set<std::uint64_t>{0, 1, 10});
}

TEST_CASE("brush in axis coordinates on a linear axis", "[head.pcp]") {
  PcpModel m = ten_frames();
  REQUIRE(m.set_fixed_range(AxisId::TimeMs, 0.0, 10.0));
  m.add_brush_normalised(AxisId::TimeMs, 0.55, 0.25);  // either order
  const Brush& b = m.brushes(AxisId::TimeMs).at(0);
  CHECK(b.lo == Approx(2.5));
  CHECK(b.hi == Approx(5.5));
  CHECK(selected(m) == std::set<std::uint64_t>{3, 4, 5});
}

TEST_CASE("brush in axis coordinates on an inverted log axis", "[head.pcp]") {
  PcpModel m = ten_frames();  // samples 1, 3, 10, 32, 100, 316, 1000, 3162, 10000, 31623
  REQUIRE(m.set_fixed_range(AxisId::Samples, 1.0, 1e4));
  REQUIRE(m.set_scale(AxisId::Samples, Scale::Log));
  m.set_inverted(AxisId::Samples, true);
  // t in [0.25, 0.5] from the bottom of an inverted axis = the upper part of
  // the data: u in [0.5, 0.75] = 10^2 .. 10^3.
  m.add_brush_normalised(AxisId::Samples, 0.25, 0.5);
  const Brush& b = m.brushes(AxisId::Samples).at(0);
  CHECK(b.lo == Approx(100.0));
  CHECK(b.hi == Approx(1000.0));
  CHECK(selected(m) == std::set<std::uint64_t>{4, 5, 6});

  SECTION("the band beyond the bottom end of an inverted axis holds the values above the range") {
    m.clear_brushes();
    m.add_brush_normalised(AxisId::Samples, AxisBands::above_t(true), 0.1);  // from the band to t = 0.1
    const Brush& high = m.brushes(AxisId::Samples).at(0);
    CHECK(high.lo == Approx(std::pow(10.0, 3.6)));
    CHECK(high.hi > 1e300);
    CHECK(selected(m) == std::set<std::uint64_t>{8, 9});  // 10000 at the end, 31623 in the band
  }
}

TEST_CASE("brush spans for drawing follow the axis", "[head.pcp]") {
  AxisSettings s;
  const AxisRange r{0.0, 10.0};
  auto span = brush_span(s, r, {2.0, 4.0});
  REQUIRE(span);
  CHECK(span->t_lo == Approx(0.2));
  CHECK(span->t_hi == Approx(0.4));
  span = brush_span(s, r, {5.0, kInf});
  REQUIRE(span);
  CHECK(span->t_hi > AxisBands::pos_infinite_t(false));
  s.inverted = true;
  span = brush_span(s, r, {2.0, 4.0});
  REQUIRE(span);
  CHECK(span->t_lo == Approx(0.6));
  CHECK(span->t_hi == Approx(0.8));
  CHECK_FALSE(brush_span(s, r, {1.0, 0.0, true, false}));
}

TEST_CASE("selected frames carry their parameters and key metrics, newest first", "[head.pcp]") {
  PcpModel m = ten_frames();
  MetricRecord other = record("b", 3);
  other.params.image_factor = 4.0;
  other.params.ess = false;
  other.time_ms = 3.5;
  other.util.reset();
  m.add(other);
  m.add_brush(AxisId::TimeMs, {3.0, 4.0});
  const auto list = m.selected_frames();
  REQUIRE(list.size() == 3);
  CHECK(list[0].frame_id == 4);
  CHECK(list[1].frame_id == 3);
  CHECK(list[1].node_id == "a");
  CHECK(list[2].frame_id == 3);
  CHECK(list[2].node_id == "b");
  CHECK(list[2].node == 1);
  CHECK(list[2].params.image_factor == 4.0);
  CHECK_FALSE(list[2].params.ess);
  CHECK(list[2].time_ms == 3.5);
  CHECK(list[2].psnr == 35.0);
  CHECK(list[2].samples == 100000.0);
  CHECK(std::isnan(list[2].values[index_of(AxisId::Util)]));
  CHECK(list[0].params.sample_dist == Approx(0.5));
  CHECK(list[0].params.ert);
  CHECK(list[1].params.sample_dist == Approx(0.4));
  CHECK_FALSE(list[1].params.ert);

  m.set_aggregation(Aggregation::Global);
  const auto wall = m.selected_frames();  // frame 3: max(3, 3.5); frame 4: 4
  REQUIRE(wall.size() == 2);
  CHECK(wall[1].node == kNoNode);
  CHECK(wall[1].node_id.empty());
  CHECK(wall[1].mixed);
  CHECK(wall[1].node_count == 2);
  CHECK(wall[1].time_ms == 3.5);
}
