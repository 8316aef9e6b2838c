// The head's cost model on a real wall: every record after a node's first
// carries predicted_ms, the time the model predicted when the frame was asked
// (no timing in the asserts: only that the predictions exist and are sane).
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <map>

#include "common/volume_io.hpp"
#include "tests/wall/wall_fixture.hpp"

using namespace voltune;
using namespace voltune::test;
using std::chrono::milliseconds;

TEST_CASE("Records come back with predicted_ms filled after each node's first frame", "[wall][cost]") {
  TestWall w(2, 96, 72, 12);
  w.start_daemons();
  auto session = w.open_session();
  const std::string volume = "jet:96x48x48";
  protocol::State state = demo_state(volume, 25, 15, w.wall);
  REQUIRE(session->set_state(state).ok());
  REQUIRE(session->wait_for_nodes(milliseconds(60'000)));
  const int frames = 6;
  const Box box = centred_box(load_volume(volume)->extent());
  for (int f = 1; f <= frames; ++f) {
    state.camera = orbit_camera(box, 25 + 5 * f, 15, 0.6);
    if (f == 4) state.params.sample_dist = 1.0;  // a setting not rendered yet: scaled counts
    if (f == 5) state.params.image_factor = 2.0;
    REQUIRE(session->set_state(state).ok());
    const FrameOutcome out = session->run_frame();
    REQUIRE(out.done.size() == 2);
    // The record of this frame in before the next is asked: the model has it.
    REQUIRE(session->drain_records(out.frame_id, milliseconds(10'000)).empty());
  }
  REQUIRE(w.records.size() == 2u * frames);
  std::map<std::string, int> seen;
  for (const auto& r : w.records) {
    INFO(r.node << " frame " << r.frame_id);
    if (seen[r.node]++ == 0) {
      CHECK_FALSE(r.predicted_ms.has_value());  // nothing to predict from yet
      continue;
    }
    REQUIRE(r.predicted_ms.has_value());
    CHECK(std::isfinite(*r.predicted_ms));
    CHECK(*r.predicted_ms > 0.0);
    CHECK(*r.predicted_ms < 1e6);
    CHECK(check_wire_ranges(r).ok());
  }
  for (const auto& n : w.wall.nodes) {
    const CostModel* model = session->cost_model(n.id);
    REQUIRE(model != nullptr);
    CHECK(model->frames_observed() == static_cast<std::size_t>(frames));
    CHECK(model->frames_ignored() == 0);
  }
  CHECK_FALSE(w.validation_reported());
}
