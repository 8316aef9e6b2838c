// Refinement passes at rest in the parallel-coordinates plot: kept apart from
// the frames of the user's settings, hidden by default, drawn in their own
// colour under the user's frames when shown, and never pushing the user's
// newest frame out of the plot.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "head/pcp/model.hpp"
#include "pcp_test_util.hpp"

using namespace voltune;
using namespace voltune::pcp;
using voltune::pcp::test::record;

namespace {

MetricRecord user_frame(const std::string& node, std::uint64_t frame, double sample_dist) {
  MetricRecord r = record(node, frame);
  r.params.sample_dist = sample_dist;
  r.time_ms = 40.0;
  return r;
}

// A pass at the reference parameters: fine sampling, slow, as a held budget refines at rest.
MetricRecord pass(const std::string& node, std::uint64_t frame, std::uint64_t k) {
  MetricRecord r = record(node, frame);
  r.params.sample_dist = 0.25;
  r.time_ms = 400.0;
  r.refine_pass = k;
  r.refine_passes = 16;
  return r;
}

// A model with history 5: three frames of the user's setting on two nodes,
// then 30 refinement passes on each.
PcpModel refined_model() {
  PcpModel m;
  m.set_nodes({"a", "b"});
  m.set_history_frames(5);
  for (std::uint64_t f = 1; f <= 3; ++f)
    for (const char* n : {"a", "b"}) m.add(user_frame(n, f, 2.0));
  for (std::uint64_t f = 4; f < 34; ++f)
    for (const char* n : {"a", "b"}) m.add(pass(n, f, (f - 4) % 16));
  return m;
}

}  // namespace

TEST_CASE("refinement passes are hidden by default and the user's frames stay", "[head.pcp]") {
  PcpModel m = refined_model();
  CHECK_FALSE(m.show_refinement());
  CHECK(m.history().size() == 2 * 3 + 2 * 5);
  CHECK(m.history().refinement_size() == 2 * 5);
  for (std::size_t node : {0u, 1u}) {
    REQUIRE(m.history().node_entries(node).size() == 3);
    CHECK(m.history().node_entries(node).back().frame_id == 3);
    CHECK(m.history().refinement_entries(node).back().frame_id == 33);
  }
  const auto& lines = m.lines();
  REQUIRE(lines.size() == 6);
  CHECK(std::none_of(lines.begin(), lines.end(), [](const PcpLine& l) { return l.refinement; }));
  // The ranges are those of what is drawn: the passes' 400 ms is not on the time axis.
  CHECK(m.range(AxisId::TimeMs).max < 100.0);
  CHECK(m.position(param_axis("sampleDist"), 2.0).kind == AxisPosition::Inside);
}

TEST_CASE("shown refinement passes draw in their own colour under the user's frames", "[head.pcp]") {
  PcpModel m = refined_model();
  m.set_show_refinement(true);
  const auto& lines = m.lines();
  REQUIRE(lines.size() == 2 * 3 + 2 * 5);
  // Passes first (drawn first, so underneath), then the user's frames.
  for (std::size_t i = 0; i < lines.size(); ++i) CHECK(lines[i].refinement == (i < 10));
  CHECK(lines.back().frame_id == 3);
  const auto colours = m.line_colours();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    CAPTURE(i);
    if (lines[i].refinement) CHECK(colours[i] == kRefinementColour);
    else CHECK(colours[i] == node_colour(lines[i].node));
  }
  // Chronological: the user's newest frame takes the newest colour, not a pass.
  m.set_colour_mode(ColourMode::Chronological);
  const auto chrono = m.line_colours();
  CHECK(chrono.back() == chronological_colour(1.0));
  CHECK(chrono.front() == kRefinementColour);
  // Hidden again: only the user's frames.
  m.set_show_refinement(false);
  CHECK(m.lines().size() == 6);
}

TEST_CASE("the wall's lines keep refinement passes apart too", "[head.pcp]") {
  PcpModel m = refined_model();
  m.set_aggregation(Aggregation::Global);
  REQUIRE(m.lines().size() == 3);
  CHECK(m.lines().back().frame_id == 3);
  m.set_show_refinement(true);
  const auto& lines = m.lines();
  REQUIRE(lines.size() == 5 + 3);
  CHECK(lines.front().refinement);
  CHECK(lines.front().node_count == 2);
  CHECK_FALSE(lines.back().refinement);
  CHECK(lines.back().frame_id == 3);
  CHECK(m.line_colours().front() == kRefinementColour);
}

TEST_CASE("renumbering nodes and trimming the history move refinement passes too", "[head.pcp]") {
  PcpModel m = refined_model();
  m.set_nodes({"b", "a"});
  CHECK(m.history().refinement_entries(0).size() == 5);
  CHECK(m.history().refinement_entries(0).front().node == 0);
  m.set_history_frames(2);
  CHECK(m.history().refinement_size() == 4);
  CHECK(m.history().node_entries(1).size() == 2);
  m.clear();
  CHECK(m.history().size() == 0);
}
