// History of the parallel-coordinates model: newest N frames per node,
// out-of-order and old records, clear, and the wall (global) aggregation.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "head/pcp/model.hpp"
#include "pcp_test_util.hpp"

using namespace voltune;
using namespace voltune::pcp;
using voltune::pcp::test::kInf;
using voltune::pcp::test::record;
using Approx = Catch::Detail::Approx;

namespace {

std::vector<std::uint64_t> frames_of(const PcpHistory& h, std::size_t node) {
  std::vector<std::uint64_t> f;
  for (const auto& e : h.node_entries(node)) f.push_back(e.frame_id);
  return f;
}

std::vector<std::uint64_t> range_of(std::uint64_t first, std::uint64_t last) {
  std::vector<std::uint64_t> f;
  for (auto i = first; i <= last; ++i) f.push_back(i);
  return f;
}

double value(const PcpLine& l, AxisId id) { return l.values[index_of(id)]; }

}  // namespace

TEST_CASE("history keeps the newest 20 frames per node by default", "[head.pcp]") {
  PcpModel m;
  CHECK(m.history_frames() == 20);
  for (std::uint64_t f = 0; f < 25; ++f) {
    m.add(record("a", f));
    if (f % 2 == 0) m.add(record("b", f));
  }
  CHECK(frames_of(m.history(), 0) == range_of(5, 24));
  CHECK(m.history().node_entries(1).size() == 13);  // b only had 13 frames
  CHECK(m.lines().size() == 33);
  CHECK(m.dropped_old() == 0);
}

TEST_CASE("records arrive in any order of nodes and frames, older than the newest N are dropped", "[head.pcp]") {
  PcpModel m;
  std::vector<std::pair<std::string, std::uint64_t>> arrivals;
  for (std::uint64_t f = 0; f < 30; ++f)
    for (const char* n : {"a", "b", "c"}) arrivals.emplace_back(n, f);
  std::mt19937 rng(7);
  std::shuffle(arrivals.begin(), arrivals.end(), rng);
  std::size_t dropped_by_hand = 0;
  std::map<std::string, std::vector<std::uint64_t>> seen;
  for (const auto& [node, f] : arrivals) {
    auto& s = seen[node];
    const bool old = s.size() >= 20 && f < *std::min_element(s.end() - 20, s.end());
    const AddOutcome out = m.add(record(node, f));
    CHECK((out == AddOutcome::DroppedOld) == old);
    if (old) ++dropped_by_hand;
    else {
      s.push_back(f);
      std::sort(s.begin(), s.end());
    }
  }
  CHECK(m.dropped_old() == dropped_by_hand);
  for (std::size_t n = 0; n < 3; ++n) {
    const auto got = frames_of(m.history(), n);
    CHECK(got.size() == 20);
    CHECK(std::is_sorted(got.begin(), got.end()));
    CHECK(got.back() == 29);
  }
  // Per-node lines: by frame, then node.
  const auto& ls = m.lines();
  for (std::size_t i = 1; i < ls.size(); ++i)
    CHECK((ls[i - 1].frame_id < ls[i].frame_id ||
           (ls[i - 1].frame_id == ls[i].frame_id && ls[i - 1].node < ls[i].node)));
}

TEST_CASE("an old record is dropped and counted, a late one within the window is kept", "[head.pcp]") {
  PcpModel m;
  m.set_history_frames(5);
  for (std::uint64_t f : {10u, 11u, 13u, 14u}) CHECK(m.add(record("a", f)) == AddOutcome::Inserted);
  CHECK(m.add(record("a", 2)) == AddOutcome::Inserted);  // not full yet: kept
  CHECK(m.add(record("a", 12)) == AddOutcome::Inserted);  // late but newer than the oldest: kept, 2 goes
  CHECK(frames_of(m.history(), 0) == range_of(10, 14));
  CHECK(m.add(record("a", 9)) == AddOutcome::DroppedOld);
  CHECK(m.add(record("a", 3)) == AddOutcome::DroppedOld);
  CHECK(m.dropped_old() == 2);
  CHECK(frames_of(m.history(), 0) == range_of(10, 14));
  // The same frame again replaces it.
  MetricRecord again = record("a", 12);
  again.time_ms = 99.0;
  CHECK(m.add(again) == AddOutcome::Replaced);
  CHECK(m.replaced() == 1);
  CHECK(m.history().node_entries(0)[2].values[index_of(AxisId::TimeMs)] == 99.0);
  CHECK(m.lines().size() == 5);
}

TEST_CASE("changing N trims the oldest frames of every node", "[head.pcp]") {
  PcpModel m;
  for (std::uint64_t f = 0; f < 20; ++f)
    for (const char* n : {"a", "b"}) m.add(record(n, f));
  REQUIRE(m.lines().size() == 40);
  m.set_history_frames(5);
  CHECK(frames_of(m.history(), 0) == range_of(15, 19));
  CHECK(frames_of(m.history(), 1) == range_of(15, 19));
  CHECK(m.lines().size() == 10);
  m.set_history_frames(8);  // growing keeps what is there and takes older frames again
  CHECK(m.lines().size() == 10);
  CHECK(m.add(record("a", 3)) == AddOutcome::Inserted);
  CHECK(frames_of(m.history(), 0).front() == 3);
  m.set_history_frames(0);  // taken as 1
  CHECK(m.history_frames() == 1);
  CHECK(frames_of(m.history(), 0) == std::vector<std::uint64_t>{19});
}

TEST_CASE("clear empties the history and its counters, keeps settings", "[head.pcp]") {
  PcpModel m;
  m.set_history_frames(3);
  for (std::uint64_t f = 0; f < 5; ++f) m.add(record("a", f));
  m.add(record("a", 0));
  REQUIRE(m.dropped_old() == 1);
  REQUIRE(m.set_fixed_range(AxisId::TimeMs, 0.0, 20.0));
  m.clear();
  CHECK(m.lines().empty());
  CHECK(m.history().size() == 0);
  CHECK(m.dropped_old() == 0);
  CHECK(m.layout(800, 400).empty());
  CHECK_FALSE(m.settings(AxisId::TimeMs).auto_range);
  CHECK(m.history_frames() == 3);
  CHECK(m.add(record("a", 0)) == AddOutcome::Inserted);
}

TEST_CASE("node order: from the wall file, unknown ids after in order of arrival", "[head.pcp]") {
  PcpModel m;
  m.add(record("stray", 1));
  m.add(record("right", 1));
  m.set_nodes({"left", "right"});
  CHECK(m.node_ids() == std::vector<std::string>{"left", "right", "stray"});
  CHECK(m.node_index("right") == 1u);
  CHECK(m.node_index("stray") == 2u);
  CHECK_FALSE(m.node_index("nobody").has_value());
  // History renumbered: the node axis and line node follow.
  const auto& ls = m.lines();
  REQUIRE(ls.size() == 2);
  CHECK(ls[0].node == 1);
  CHECK(value(ls[0], AxisId::Node) == 1.0);
  CHECK(ls[1].node == 2);
  m.add(record("left", 2));
  CHECK(m.lines().back().node == 0);
}

TEST_CASE("per-node aggregation: one line per record with its own values", "[head.pcp]") {
  PcpModel m;
  MetricRecord a = record("a", 7), b = record("b", 7);
  a.time_ms = 5.0;
  b.time_ms = 9.0;
  m.add(a);
  m.add(b);
  REQUIRE(m.lines().size() == 2);
  CHECK(value(m.lines()[0], AxisId::TimeMs) == 5.0);
  CHECK(value(m.lines()[1], AxisId::TimeMs) == 9.0);
  CHECK(m.lines()[0].node_count == 1);
}

TEST_CASE("global aggregation: slowest node, summed counters, recomputed ert_percent", "[head.pcp]") {
  PcpModel m;
  m.set_aggregation(Aggregation::Global);
  MetricRecord r[3] = {record("a", 7), record("b", 7), record("c", 7)};
  const double times[3] = {5.0, 9.0, 7.0};
  for (int i = 0; i < 3; ++i) {
    r[i].time_ms = times[i];
    r[i].frame_ms = 10.0 + times[i];
    r[i].samples = 1000u * static_cast<unsigned>(i + 1);
    r[i].non_empty = 100u * static_cast<unsigned>(i + 1);
    r[i].rays = 100u * static_cast<unsigned>(i + 1);  // 100, 200, 300
    r[i].td = 10;
    r[i].iterations = 50;
    r[i].util = 40.0 + 10.0 * i;
  }
  r[0].ert_rays = 0;
  r[1].ert_rays = 100;
  r[2].ert_rays = 300;  // 400 of 600 rays
  r[0].ert_percent = 0.0;
  r[1].ert_percent = 50.0;
  r[2].ert_percent = 100.0;
  m.add(r[2]);  // any order
  m.add(r[0]);
  m.add(r[1]);
  REQUIRE(m.lines().size() == 1);
  const PcpLine& l = m.lines()[0];
  CHECK(l.node == kNoNode);
  CHECK(l.node_count == 3);
  CHECK(l.frame_id == 7);
  CHECK(value(l, AxisId::TimeMs) == 9.0);
  CHECK(value(l, AxisId::FrameMs) == 19.0);
  CHECK(value(l, AxisId::Samples) == 6000.0);
  CHECK(value(l, AxisId::NonEmpty) == 600.0);
  CHECK(value(l, AxisId::Rays) == 600.0);
  CHECK(value(l, AxisId::Td) == 30.0);
  CHECK(value(l, AxisId::Iterations) == 150.0);
  CHECK(value(l, AxisId::ErtPercent) == Approx(100.0 * 400.0 / 600.0));  // not the mean 50
  CHECK(value(l, AxisId::Util) == Approx(50.0));
  CHECK(value(l, AxisId::Frame) == 7.0);
  CHECK(std::isnan(value(l, AxisId::Node)));
  CHECK_FALSE(l.mixed);

  SECTION("ert_percent falls back to the mean without ert_rays") {
    r[1].ert_rays.reset();
    m.add(r[1]);
    CHECK(value(m.lines()[0], AxisId::ErtPercent) == Approx(50.0));
  }
  SECTION("a metric some nodes lack is combined over those that have it") {
    r[1].time_ms.reset();
    r[0].util.reset();
    m.add(r[1]);
    m.add(r[0]);
    CHECK(value(m.lines()[0], AxisId::TimeMs) == 7.0);
    CHECK(value(m.lines()[0], AxisId::Util) == Approx(55.0));
  }
}

TEST_CASE("global PSNR pools the squared error, weighted by tile pixels", "[head.pcp]") {
  PcpModel m;
  m.set_aggregation(Aggregation::Global);
  MetricRecord a = record("a", 1), b = record("b", 1);
  a.view.tile = {0, 0, 100, 100};
  b.view.tile = {100, 0, 300, 100};
  a.psnr = 30.0;  // mse 65025 / 10^3 = 65.025
  b.psnr = 40.0;  // mse 6.5025
  a.mssim = 0.8;
  b.mssim = 0.9;
  m.add(a);
  m.add(b);
  // (65.025 * 1 + 6.5025 * 3) / 4 = 21.133125; 10 log10(65025 / 21.133125) = 34.8812 dB
  // (the mean in dB would be 37.5).
  CHECK(value(m.lines()[0], AxisId::Psnr) == Approx(34.881166).epsilon(1e-6));
  CHECK(value(m.lines()[0], AxisId::Mssim) == Approx((0.8 * 1 + 0.9 * 3) / 4.0));

  SECTION("equal weights when tile sizes are unknown") {
    a.view.tile = {};
    m.add(a);
    // (65.025 + 6.5025) / 2 = 35.76375 -> 32.5964 dB
    CHECK(value(m.lines()[0], AxisId::Psnr) == Approx(32.596373).epsilon(1e-6));
    CHECK(value(m.lines()[0], AxisId::Mssim) == Approx(0.85));
  }
  SECTION("one identical tile does not make the wall identical") {
    a.view.tile = {};
    b.view.tile = {};
    b.psnr = kInf;
    m.add(a);
    m.add(b);
    CHECK(value(m.lines()[0], AxisId::Psnr) == Approx(33.0103).epsilon(1e-5));  // mse 65.025 / 2
  }
  SECTION("all tiles identical: +inf") {
    a.psnr = kInf;
    b.psnr = kInf;
    m.add(a);
    m.add(b);
    CHECK(value(m.lines()[0], AxisId::Psnr) == kInf);
  }
  SECTION("no tile has a reference: absent") {
    a.psnr.reset();
    b.psnr.reset();
    m.add(a);
    m.add(b);
    CHECK(std::isnan(value(m.lines()[0], AxisId::Psnr)));
  }
}

TEST_CASE("global parameters come from the first node, disagreement is flagged", "[head.pcp]") {
  PcpModel m;
  m.set_nodes({"a", "b"});
  m.set_aggregation(Aggregation::Global);
  MetricRecord a = record("a", 3), b = record("b", 3);
  a.params.sample_dist = 0.5;
  b.params.sample_dist = 0.5;
  m.add(b);
  m.add(a);
  CHECK_FALSE(m.lines()[0].mixed);
  b.params.sample_dist = 1.0;
  m.add(b);
  const PcpLine& l = m.lines()[0];
  CHECK(l.mixed);
  CHECK(l.params.sample_dist == 0.5);  // node a comes first in node order, whatever arrived first
  CHECK(value(l, param_axis("sampleDist")) == 0.5);
}

TEST_CASE("global lines: one per frame, the newest N frames", "[head.pcp]") {
  PcpModel m;
  m.set_history_frames(4);
  m.set_aggregation(Aggregation::Global);
  for (std::uint64_t f = 0; f < 6; ++f) m.add(record("a", f));
  for (std::uint64_t f = 2; f < 8; ++f) m.add(record("b", f));  // b runs ahead
  const auto& ls = m.lines();
  REQUIRE(ls.size() == 4);
  CHECK(ls.front().frame_id == 4);
  CHECK(ls.back().frame_id == 7);
  CHECK(ls[0].node_count == 2);  // frame 4: both
  CHECK(ls[3].node_count == 1);  // frame 7: only b
  m.set_aggregation(Aggregation::PerNode);
  CHECK(m.lines().size() == 8);
}

TEST_CASE("nodes whose newest record waits for its reference are counted, older pending frames are not", "[head.pcp]") {
  PcpModel m;
  m.set_nodes({"a", "b", "c"});
  CHECK(m.history().reference_pending_nodes() == 0);
  for (const char* node : {"a", "b", "c"}) {
    MetricRecord r = record(node, 1);
    r.reference_pending = true;  // a TF edit: every node renders the new reference
    m.add(r);
  }
  CHECK(m.history().reference_pending_nodes() == 3);
  MetricRecord landed = record("a", 2);
  landed.psnr = 40.0;  // a's reference landed
  m.add(landed);
  CHECK(m.history().reference_pending_nodes() == 2);
  MetricRecord late = record("b", 0);  // an older frame arriving late does not change b's newest
  m.add(late);
  CHECK(m.history().reference_pending_nodes() == 2);
  CHECK(m.history().node_entries(1).back().reference_pending);
}
