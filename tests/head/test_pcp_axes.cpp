// Axes of the parallel-coordinates model: the definition table, order and
// reordering, ranges, linear / log / inverted mapping, bands and ticks.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "head/pcp/model.hpp"
#include "pcp_test_util.hpp"

using namespace voltune;
using namespace voltune::pcp;
using voltune::pcp::test::kInf;
using voltune::pcp::test::kNaN;
using voltune::pcp::test::record;
using Approx = Catch::Detail::Approx;

TEST_CASE("axis table covers every axis once, in id order", "[head.pcp]") {
  const auto defs = axis_defs();
  REQUIRE(defs.size() == kAxisCount);
  std::set<std::string> keys;
  for (std::size_t i = 0; i < defs.size(); ++i) {
    CHECK(index_of(defs[i].id) == i);
    CHECK(&axis_def(defs[i].id) == &defs[i]);
    CHECK_FALSE(defs[i].label.empty());
    CHECK(defs[i].extract != nullptr);
    keys.insert(std::string(defs[i].key));
  }
  CHECK(keys.size() == kAxisCount);
  CHECK(kAxisCount == 28);  // 14 metrics (predicted_ms, refine_pass last), 12 parameters, frame, node
  CHECK(axis_by_key("essGrid") == param_axis("essGrid"));
  CHECK(axis_by_key("pregrad") == param_axis("pregrad"));
  CHECK(axis_by_key("time_ms") == AxisId::TimeMs);
  CHECK(axis_by_key("sampleDist") == param_axis("sampleDist"));
  CHECK_FALSE(axis_by_key("nonsense").has_value());
  CHECK(axis_def(param_axis("ert")).kind == AxisKind::Toggle);
  CHECK(axis_def(AxisId::Node).kind == AxisKind::Categorical);
}

TEST_CASE("extract_values reads every axis of a record once", "[head.pcp]") {
  MetricRecord r = record("a", 42);
  r.params.sample_dist = 0.25;
  r.params.image_factor = 2.0;
  r.params.ert = false;
  r.params.ess_factor = 8;
  r.util.reset();
  r.psnr = kInf;
  const AxisValues v = extract_values(r, 3);
  CHECK(v[index_of(AxisId::Node)] == 3.0);
  CHECK(v[index_of(AxisId::Frame)] == 42.0);
  CHECK(v[index_of(param_axis("sampleDist"))] == 0.25);
  CHECK(v[index_of(param_axis("imageFactor"))] == 2.0);
  CHECK(v[index_of(param_axis("ert"))] == 0.0);
  CHECK(v[index_of(param_axis("ess"))] == 1.0);
  CHECK(v[index_of(param_axis("essFactor"))] == 8.0);
  CHECK(v[index_of(AxisId::Samples)] == 100000.0);
  CHECK(v[index_of(AxisId::TimeMs)] == 10.0);
  CHECK(v[index_of(AxisId::FrameMs)] == 12.0);
  CHECK(std::isnan(v[index_of(AxisId::Util)]));
  CHECK(v[index_of(AxisId::Psnr)] == kInf);
  CHECK(v[index_of(AxisId::Ssim)] == 0.93);
  CHECK(std::isnan(v[index_of(AxisId::PredictedMs)]));  // no prediction in this record
  r.predicted_ms = 9.5;
  CHECK(extract_values(r, 3)[index_of(AxisId::PredictedMs)] == 9.5);
  CHECK(axis_by_key("predicted_ms") == AxisId::PredictedMs);
  CHECK_FALSE(default_axis_settings(AxisId::PredictedMs).visible);
  CHECK(std::isnan(v[index_of(AxisId::RefinePass)]));  // not a refinement pass
  MetricRecord pass = r;
  pass.refine_pass = 7;
  pass.refine_passes = 25;
  CHECK(extract_values(pass, 3)[index_of(AxisId::RefinePass)] == 7.0);
  CHECK(axis_by_key("refine_pass") == AxisId::RefinePass);
  CHECK_FALSE(default_axis_settings(AxisId::RefinePass).visible);
}

TEST_CASE("default axis order and the visible subset", "[head.pcp]") {
  PcpModel m;
  REQUIRE(m.axis_order().size() == kAxisCount);
  const std::vector<AxisId> expected{AxisId::Node,    param_axis("sampleDist"), param_axis("imageFactor"), param_axis("ert"),
                                     param_axis("ess"),     param_axis("adaptive"),   AxisId::Samples,     AxisId::ErtPercent,
                                     AxisId::Td,      AxisId::TimeMs,     AxisId::Psnr,        AxisId::Mssim};
  CHECK(m.visible_axes() == expected);

  m.set_visible(param_axis("ert"), false);
  m.set_visible(AxisId::Frame, true);
  const auto v = m.visible_axes();
  REQUIRE(v.size() == 12);
  CHECK(v[0] == AxisId::Node);
  CHECK(v[1] == AxisId::Frame);  // takes its place in the full order
  CHECK(std::find(v.begin(), v.end(), param_axis("ert")) == v.end());
  m.set_visible(param_axis("ert"), true);
  CHECK(m.visible_axes()[4] == param_axis("ert"));  // back where it was
}

TEST_CASE("move_axis has drag-to-reorder semantics", "[head.pcp]") {
  PcpModel m;
  const auto before = m.axis_order();
  SECTION("forward: the axis lands at the target, those between shift left") {
    REQUIRE(m.move_axis(0, 3));
    const auto& o = m.axis_order();
    CHECK(o[0] == before[1]);
    CHECK(o[1] == before[2]);
    CHECK(o[2] == before[3]);
    CHECK(o[3] == before[0]);
    CHECK(o[4] == before[4]);
  }
  SECTION("backward") {
    REQUIRE(m.move_axis(5, 1));
    const auto& o = m.axis_order();
    CHECK(o[0] == before[0]);
    CHECK(o[1] == before[5]);
    CHECK(o[2] == before[1]);
    CHECK(o[5] == before[4]);
    CHECK(o[6] == before[6]);
  }
  SECTION("same place and out of range change nothing") {
    CHECK(m.move_axis(2, 2));
    CHECK_FALSE(m.move_axis(0, kAxisCount));
    CHECK_FALSE(m.move_axis(kAxisCount, 0));
    CHECK(m.axis_order() == before);
  }
}

TEST_CASE("move_visible_axis reorders among the visible axes and leaves hidden ones in place", "[head.pcp]") {
  PcpModel m;
  const auto vis = m.visible_axes();
  const auto frame_slot = [&] {
    const auto& o = m.axis_order();
    return std::find(o.begin(), o.end(), AxisId::Frame) - o.begin();
  };
  const auto slot_before = frame_slot();

  REQUIRE(m.move_visible_axis(0, 11));  // node to the far right
  auto now = m.visible_axes();
  CHECK(now.back() == AxisId::Node);
  CHECK(now.front() == vis[1]);
  CHECK(now[10] == vis[11]);
  CHECK(frame_slot() == slot_before);  // the hidden frame axis did not move

  REQUIRE(m.move_visible_axis(10, 2));  // mssim (now last but one) after imageFactor
  now = m.visible_axes();
  CHECK(now[2] == AxisId::Mssim);
  CHECK(now[1] == vis[2]);
  CHECK(now[3] == vis[3]);
  CHECK_FALSE(m.move_visible_axis(12, 0));
  CHECK(m.visible_axes() == now);
}

TEST_CASE("linear mapping of a fixed range, outliers to the bands, inversion", "[head.pcp]") {
  PcpModel m;
  REQUIRE(m.set_fixed_range(AxisId::TimeMs, 0.0, 10.0));
  CHECK(m.range(AxisId::TimeMs).min == 0.0);
  CHECK(m.range(AxisId::TimeMs).max == 10.0);
  CHECK(*m.normalised(AxisId::TimeMs, 0.0) == Approx(0.0f));
  CHECK(*m.normalised(AxisId::TimeMs, 2.5) == Approx(0.25f));
  CHECK(*m.normalised(AxisId::TimeMs, 10.0) == Approx(1.0f));

  auto above = m.position(AxisId::TimeMs, 12.0);
  CHECK(above.kind == AxisPosition::Above);
  CHECK(above.t > 1.0);
  auto below = m.position(AxisId::TimeMs, -1.0);
  CHECK(below.kind == AxisPosition::Below);
  CHECK(below.t < 0.0);
  CHECK_FALSE(m.normalised(AxisId::TimeMs, 12.0).has_value());

  m.set_inverted(AxisId::TimeMs, true);
  CHECK(*m.normalised(AxisId::TimeMs, 2.5) == Approx(0.75f));
  CHECK(*m.normalised(AxisId::TimeMs, 10.0) == Approx(0.0f));
  above = m.position(AxisId::TimeMs, 12.0);
  CHECK(above.kind == AxisPosition::Above);
  CHECK(above.t < 0.0);  // data-high end is at the bottom now
  CHECK(m.position(AxisId::TimeMs, -1.0).t > 1.0);
}

TEST_CASE("fixed range and scale changes are checked", "[head.pcp]") {
  PcpModel m;
  CHECK_FALSE(m.set_fixed_range(AxisId::TimeMs, 5.0, 5.0));
  CHECK_FALSE(m.set_fixed_range(AxisId::TimeMs, 6.0, 5.0));
  CHECK_FALSE(m.set_fixed_range(AxisId::TimeMs, 0.0, kInf));
  const auto bad = m.set_fixed_range(AxisId::TimeMs, kNaN, 1.0);
  REQUIRE_FALSE(bad);
  CHECK(bad.error().message.find("time_ms") != std::string::npos);
  CHECK(m.settings(AxisId::TimeMs).auto_range);  // unchanged

  CHECK_FALSE(m.set_scale(param_axis("ert"), Scale::Log));
  CHECK_FALSE(m.set_scale(AxisId::Node, Scale::Log));
  REQUIRE(m.set_fixed_range(AxisId::Samples, 0.0, 100.0));
  CHECK_FALSE(m.set_scale(AxisId::Samples, Scale::Log));  // min 0 on a log axis
  CHECK(m.settings(AxisId::Samples).scale == Scale::Linear);
  REQUIRE(m.set_fixed_range(AxisId::Samples, 1.0, 100.0));
  REQUIRE(m.set_scale(AxisId::Samples, Scale::Log));
  CHECK_FALSE(m.set_fixed_range(AxisId::Samples, -1.0, 100.0));
}

TEST_CASE("log mapping: decades evenly spaced, non-positive values to the band below", "[head.pcp]") {
  PcpModel m;
  REQUIRE(m.set_fixed_range(AxisId::Samples, 1.0, 1000.0));
  REQUIRE(m.set_scale(AxisId::Samples, Scale::Log));
  CHECK(*m.normalised(AxisId::Samples, 1.0) == Approx(0.0f));
  CHECK(*m.normalised(AxisId::Samples, 10.0) == Approx(1.0f / 3.0f));
  CHECK(*m.normalised(AxisId::Samples, 100.0) == Approx(2.0f / 3.0f));
  CHECK(m.position(AxisId::Samples, 0.0).kind == AxisPosition::Below);
  CHECK(m.position(AxisId::Samples, -5.0).kind == AxisPosition::Below);
  CHECK(m.position(AxisId::Samples, 1e4).kind == AxisPosition::Above);

  // Auto range on a log axis skips non-positive values and pads in log space.
  m.set_auto_range(AxisId::Samples, 0.0);
  MetricRecord a = record("a", 1), b = record("a", 2), c = record("a", 3);
  a.samples = 10;
  b.samples = 1000;
  c.samples = 0;
  m.add(a);
  m.add(b);
  m.add(c);
  CHECK(m.range(AxisId::Samples).min == Approx(10.0));
  CHECK(m.range(AxisId::Samples).max == Approx(1000.0));
  CHECK(*m.normalised(AxisId::Samples, 100.0) == Approx(0.5f));
  CHECK(m.position(AxisId::Samples, 0.0).kind == AxisPosition::Below);  // still drawn, in the band
}

TEST_CASE("auto range pads the data, constant data maps to the middle", "[head.pcp]") {
  PcpModel m;
  SECTION("padded by 5% of the span") {
    for (std::uint64_t f = 0; f < 3; ++f) {
      MetricRecord r = record("a", f);
      r.time_ms = 10.0 + 5.0 * static_cast<double>(f);  // 10, 15, 20
      m.add(r);
    }
    CHECK(m.range(AxisId::TimeMs).min == Approx(9.5));
    CHECK(m.range(AxisId::TimeMs).max == Approx(20.5));
    CHECK(*m.normalised(AxisId::TimeMs, 15.0) == Approx(0.5f));
    CHECK(m.position(AxisId::TimeMs, 10.0).kind == AxisPosition::Inside);
  }
  SECTION("constant data, zero included, linear and log") {
    for (std::uint64_t f = 0; f < 4; ++f) {
      MetricRecord r = record("a", f);
      r.time_ms = 7.0;
      r.td = 0;
      m.add(r);
    }
    CHECK(*m.normalised(AxisId::TimeMs, 7.0) == Approx(0.5f));
    CHECK(*m.normalised(AxisId::Td, 0.0) == Approx(0.5f));
    const AxisRange r = m.range(AxisId::TimeMs);
    CHECK(r.min < r.max);
    REQUIRE(m.set_scale(AxisId::TimeMs, Scale::Log));
    CHECK(*m.normalised(AxisId::TimeMs, 7.0) == Approx(0.5f));
  }
  SECTION("no data") {
    const AxisRange r = m.range(AxisId::TimeMs);
    CHECK(r.min < r.max);
    CHECK(m.position(AxisId::TimeMs, std::nullopt).kind == AxisPosition::Missing);
  }
  SECTION("toggle and node axes place their categories evenly") {
    m.set_nodes({"a", "b", "c", "d"});
    CHECK(*m.normalised(param_axis("ert"), 0.0) == Approx(0.25f));
    CHECK(*m.normalised(param_axis("ert"), 1.0) == Approx(0.75f));
    CHECK(*m.normalised(AxisId::Node, 0.0) == Approx(0.125f));
    CHECK(*m.normalised(AxisId::Node, 3.0) == Approx(0.875f));
    PcpModel single;
    single.add(record("only", 1));
    CHECK(*single.normalised(AxisId::Node, 0.0) == Approx(0.5f));
  }
}

TEST_CASE("infinities and missing values have their own bands, never dropped", "[head.pcp]") {
  PcpModel m;
  REQUIRE(m.set_fixed_range(AxisId::Psnr, 20.0, 50.0));
  const AxisPosition above = m.position(AxisId::Psnr, 60.0);
  const AxisPosition inf = m.position(AxisId::Psnr, kInf);
  const AxisPosition ninf = m.position(AxisId::Psnr, -kInf);
  const AxisPosition nan = m.position(AxisId::Psnr, kNaN);
  const AxisPosition absent = m.position(AxisId::Psnr, std::nullopt);
  CHECK(inf.kind == AxisPosition::Infinite);
  CHECK(inf.t > above.t);  // beyond the outlier band at the top
  CHECK(ninf.kind == AxisPosition::Infinite);
  CHECK(ninf.t < 0.0);
  CHECK(nan.kind == AxisPosition::Missing);
  CHECK(absent.kind == AxisPosition::Missing);
  CHECK(nan.t < ninf.t);  // missing is the lowest band
  CHECK(nan.t == absent.t);

  m.set_inverted(AxisId::Psnr, true);
  CHECK(m.position(AxisId::Psnr, kInf).t < 0.0);   // +inf beyond the (now lower) data-high end
  CHECK(m.position(AxisId::Psnr, -kInf).t > 1.0);
  CHECK(m.position(AxisId::Psnr, kNaN).t == nan.t);  // missing stays at the bottom
  CHECK(m.position(AxisId::Psnr, kNaN).t < m.position(AxisId::Psnr, kInf).t);

  // Auto range ignores the infinities.
  PcpModel a;
  MetricRecord r1 = record("a", 1), r2 = record("a", 2), r3 = record("a", 3);
  r1.psnr = 30.0;
  r2.psnr = 40.0;
  r3.psnr = kInf;
  a.add(r1);
  a.add(r2);
  a.add(r3);
  CHECK(a.range(AxisId::Psnr).max == Approx(40.5));
  CHECK(a.position(AxisId::Psnr, kInf).kind == AxisPosition::Infinite);
}

TEST_CASE("ticks: nice linear steps, decades on log axes, category names", "[head.pcp]") {
  const AxisDef& time = axis_def(AxisId::TimeMs);
  AxisSettings s;
  auto values = [](const std::vector<Tick>& ts) {
    std::vector<double> v;
    for (const auto& t : ts) v.push_back(t.value);
    return v;
  };
  auto ts = axis_ticks(time, s, {0.0, 10.0}, {}, 5);
  CHECK(values(ts) == std::vector<double>{0, 2, 4, 6, 8, 10});
  CHECK(ts[1].label == "2");
  CHECK(ts[1].t == Approx(0.2));
  ts = axis_ticks(time, s, {0.13, 0.52}, {}, 5);
  CHECK(values(ts).size() >= 3);
  for (const auto& t : ts) CHECK((t.t >= 0.0 && t.t <= 1.0));
  CHECK(ts[0].label == "0.2");

  s.scale = Scale::Log;
  ts = axis_ticks(axis_def(AxisId::Samples), s, {1.0, 1e4}, {}, 5);
  CHECK(values(ts) == std::vector<double>{1, 10, 100, 1000, 10000});
  CHECK(ts[4].label == "10k");
  CHECK(ts[2].t == Approx(0.5));
  ts = axis_ticks(axis_def(AxisId::Samples), s, {1.0, 60.0}, {}, 5);
  CHECK(values(ts) == std::vector<double>{1, 2, 5, 10, 20, 50});
  s.inverted = true;
  ts = axis_ticks(axis_def(AxisId::Samples), s, {1.0, 1e4}, {}, 5);
  CHECK(ts.front().t == Approx(1.0));  // 1 at the top of an inverted axis

  AxisSettings plain;
  ts = axis_ticks(axis_def(param_axis("ert")), plain, {-0.5, 1.5}, {}, 5);
  REQUIRE(ts.size() == 2);
  CHECK(ts[0].label == "off");
  CHECK(ts[1].label == "on");
  const std::vector<std::string> names{"left", "right"};
  ts = axis_ticks(axis_def(AxisId::Node), plain, {-0.5, 1.5}, names, 5);
  REQUIRE(ts.size() == 2);
  CHECK(ts[1].label == "right");
  ts = axis_ticks(axis_def(AxisId::Frame), plain, {100.0, 102.0}, {}, 8);
  CHECK(values(ts) == std::vector<double>{100, 101, 102});  // no fractional frames
}

TEST_CASE("tick labels stay short", "[head.pcp]") {
  CHECK(format_tick(0.0, 1.0) == "0");
  CHECK(format_tick(0.25, 0.05) == "0.25");
  CHECK(format_tick(1500000.0, 500000.0) == "1.5M");
  CHECK(format_tick(20000.0, 10000.0) == "20k");
  CHECK(format_tick(3e9, 1e9) == "3G");
  CHECK(format_tick(999.0, 1.0) == "999");
  CHECK(format_tick(-2.5, 0.5) == "-2.5");
}

TEST_CASE("the lever axes show what ran: essGrid from the parameters, pregrad from the variant", "[head.pcp]") {
  MetricRecord r;
  r.params.ess_grid = false;
  r.params.gradients = GradientSource::Auto;
  r.variant = "shading+pregrad+ert+ess+adaptive+counters";
  CHECK(axis_def(param_axis("essGrid")).extract(r, 0) == 0.0);
  CHECK(axis_def(param_axis("pregrad")).extract(r, 0) == 1.0);
  r.variant = "ert+ess+adaptive+grid+counters";  // auto without shading: the scalar texture
  r.params.ess_grid = true;
  CHECK(axis_def(param_axis("essGrid")).extract(r, 0) == 1.0);
  CHECK(axis_def(param_axis("pregrad")).extract(r, 0) == 0.0);
}
