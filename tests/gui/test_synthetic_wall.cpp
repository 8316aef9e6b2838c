// The synthetic wall against the head's real wall link: every simulated
// node joins, frames complete with one record and one preview tile per node,
// the session rejects nothing, the records follow the parameters the head
// sets, and the planted slow node is the outlier.
#include <algorithm>
#include <chrono>
#include <thread>

#include <catch2/catch.hpp>

#include "common/transfer_function.hpp"
#include "head/gui/synthetic_wall.hpp"
#include "head/gui/wall_link.hpp"
#include "head/wall/session_script.hpp"
#include "head/pcp/node_summary.hpp"

using namespace voltune;
using namespace voltune::gui;
using Clock = std::chrono::steady_clock;

TEST_CASE("A synthetic wall of 12 nodes drives the wall link like real daemons", "[gui.synthetic]") {
  pcp::SyntheticSpec spec;
  spec.nodes = 12;
  spec.seed = 4;
  spec.slow_nodes = 1;
  spec.tile_width = 64;  // small tiles: fast frames
  spec.tile_height = 36;
  auto wall = synthetic_wall_config(spec);
  REQUIRE(wall);
  CHECK(wall->nodes.size() == 12);
  pcp::PcpModel model;
  model.set_history_frames(10);
  protocol::State initial;
  initial.volume = "jet:90x40x40";
  initial.transfer_function = *preset_transfer_function("jet");
  initial.camera = camera_at({20.0, 15.0, 0.5}, Box{});
  initial.params.sample_dist = 1.0;
  auto opened = WallLink::open(*wall, initial, model, 128);
  REQUIRE(opened);
  WallLink& link = **opened;
  // Paused until all twelve are live: a frame asked while a node is still
  // joining is not asked of it, and its answer is (rightly) refused.
  link.set_paused(true);
  auto nodes = SyntheticWall::start(*wall, spec);

  const auto pump_until = [&](auto done, double seconds) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < deadline) {
      link.update(128);
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  };
  REQUIRE(pump_until([&] {
    const auto& ns = link.nodes();
    return ns.size() == 12 && std::all_of(ns.begin(), ns.end(), [](const NodeView& v) { return v.live; });
  }, 30.0));
  link.set_paused(false);
  REQUIRE(pump_until([&] { return link.stats().full_frames >= 4; }, 30.0));
  std::string events;
  for (const std::string& e : link.events()) events += e + "\n";
  for (const auto& n : link.nodes()) {
    CHECK(n.live);
    INFO(n.id << ": " << n.last_error << "\nthe head's events:\n" << events);
    CHECK(n.rejected == 0);
    CHECK(n.last_error.empty());
  }
  REQUIRE(pump_until([&] { return model.lines().size() >= 12 * 4; }, 10.0));
  const MetricRecord* r = link.record("n003", 2);
  REQUIRE(r != nullptr);
  CHECK(r->params.sample_dist == 1.0);
  CHECK(r->volume == "jet:90x40x40");
  for (std::size_t i = 0; i < 12; ++i) CHECK(link.preview().node_frames[i] >= 1);

  // A parameter change reaches the records of the frames asked after it.
  RenderParams p = initial.params;
  p.sample_dist = 2.0;
  link.set_params(p);
  const std::uint64_t before = link.stats().last_frame_id;
  REQUIRE(pump_until([&] {
    const MetricRecord* later = link.record("n000", before + 2);
    return later != nullptr && later->params.sample_dist == 2.0;
  }, 15.0));

  const pcp::OutlierReport out = pcp::find_outliers(model.history());
  REQUIRE(out.outliers.size() == 1);
  CHECK(model.node_ids()[out.outliers[0].node] == pcp::synthetic_node_id(pcp::synthetic_slow_nodes(spec)[0]));
}

TEST_CASE("synthetic wall configs refuse node counts out of range", "[gui.synthetic]") {
  pcp::SyntheticSpec spec;
  spec.nodes = 0;
  CHECK_FALSE(synthetic_wall_config(spec));
  spec.nodes = pcp::kMaxSyntheticNodes + 1;
  const auto w = synthetic_wall_config(spec);
  REQUIRE_FALSE(w);
  CHECK(w.error().message.find("--synthetic") != std::string::npos);
}
