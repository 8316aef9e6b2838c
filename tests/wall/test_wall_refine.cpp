// Refinement at rest (issue 15.3) end to end: `run` with a budget and
// refine_at_rest on a 2-node wall of real daemons. While the camera moves the
// controller's frames; at rest every frame is a refinement pass, the last one
// leaves every tile equal to its reference (PSNR infinite); a move drops back
// to the controller's setting at once. The budget is far below any frame's
// time, so what the controller and the stride choose does not depend on the
// machine's speed.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "common/record_store.hpp"
#include "head/wall/run_command.hpp"
#include "head/wall/run_control.hpp"
#include "head/wall/session_script.hpp"
#include "tests/wall/wall_fixture.hpp"

using namespace voltune;
using namespace voltune::test;

TEST_CASE("At rest the wall refines to the reference and a move drops back at once", "[wall][refine]") {
  TestWall w(2, 96, 72, 12);
  w.start_daemons();
  auto script = session_script_from_json(nlohmann::json::parse(R"({
    "volume": "jet:96x48x48", "transfer_function": "jet", "camera": "orbit:20,10,0.6",
    "budget_ms": 0.001, "refine_at_rest": true,
    "steps": [{"name": "move", "camera_path": ["orbit:20,10,0.6", "orbit:40,10,0.6"], "frames": 3,
               "capture_reference": "every_frame"},
              {"name": "rest", "camera": "orbit:40,10,0.6", "frames": 66, "capture_reference": "every_frame"},
              {"name": "move again", "camera_path": ["orbit:40,10,0.6", "orbit:60,10,0.6"], "frames": 3,
               "capture_reference": "every_frame"}]})"),
                                        "script");
  REQUIRE(script);
  RunOptions options;
  options.out_dir = w.dir + "/run-refine";
  options.join_timeout = std::chrono::milliseconds(60'000);
  REQUIRE(run_session(w.wall, *script, options) == 0);
  auto read = read_records(options.out_dir + "/metrics.jsonl");
  REQUIRE(read);
  const auto& records = read->records;
  REQUIRE(records.size() == 2u * 72u);
  const RenderParams reference = script->reference_params;
  std::map<std::uint64_t, std::vector<const MetricRecord*>> by_frame;
  for (const auto& r : records) by_frame[r.frame_id].push_back(&r);
  for (const auto& [id, frame] : by_frame) {
    for (const MetricRecord* r : frame) {
      INFO(r->node << " frame " << id);
      REQUIRE(r->psnr.has_value());  // every frame measured against its reference
      // Frame 70, the first of the new path, starts where the rest was: still at rest.
      if (id == 70) continue;
      if (id <= 3 || id >= 71) {
        // The controller's frame, not a pass of the reference (which setting
        // it picks in the first frames is test_wall_control's subject).
        CHECK_FALSE(r->refine_pass.has_value());
        CHECK_FALSE(r->params == reference);
        CHECK(std::isfinite(*r->psnr));
      } else {
        // Resting: pass k of 64 (the tightest stride), the reference's params.
        REQUIRE(r->refine_pass.has_value());
        CHECK(*r->refine_passes == 64u);
        CHECK(*r->refine_pass == (id - 4) % 64);
        CHECK(r->params == reference);
        if (id - 4 >= 63) CHECK(std::isinf(*r->psnr));  // every lattice done: the reference itself
        if (id - 4 < 32) CHECK(std::isfinite(*r->psnr));
      }
    }
  }
  // Per node, MS-SSIM rises from the controlled frame to 1 over the passes.
  const auto mssim_of = [&](std::uint64_t frame, const std::string& node) {
    for (const MetricRecord* r : by_frame[frame]) {
      if (r->node == node) return *r->mssim;
    }
    FAIL("no record of " << node << " for frame " << frame);
    return 0.0;
  };
  for (const auto& n : w.wall.nodes) {
    INFO(n.id);
    CHECK(mssim_of(3, n.id) < mssim_of(4 + 48, n.id));
    CHECK(mssim_of(4 + 63, n.id) == Approx(1.0).margin(1e-12));
  }

  std::ifstream in(options.out_dir + "/summary.json");
  const auto summary = nlohmann::json::parse(in);
  REQUIRE(summary["refinement"].is_array());
  const auto& rest = summary["refinement"][0];
  CHECK(rest["stride"] == 8);
  CHECK(rest["passes"] == 64);
  CHECK(rest["frames"].get<int>() >= 66);
  CHECK(rest["ms_to_reference"].is_number());
  // The wall's MS-SSIM of the frame before the rest (area-weighted over the tiles).
  const double before_wall = rest["mssim_before"].get<double>();
  CHECK(before_wall >= std::min(*by_frame[3][0]->mssim, *by_frame[3][1]->mssim) - 1e-12);
  CHECK(before_wall <= std::max(*by_frame[3][0]->mssim, *by_frame[3][1]->mssim) + 1e-12);
  CHECK(before_wall < 1.0);
  // The controlled frames' summary holds the moving frames only.
  CHECK(summary["control"]["frames"].get<int>() <= 6);
  CHECK_FALSE(w.validation_reported());
}

TEST_CASE("refine_at_rest must be a boolean", "[wall][refine]") {
  auto s = session_script_from_json(nlohmann::json::parse(R"({"volume": "ml:64", "refine_at_rest": 1,
                                                               "steps": [{"frames": 1}]})"),
                                    "s.json");
  REQUIRE_FALSE(s);
  CHECK(s.error().message == "s.json.refine_at_rest: must be true or false");
}

TEST_CASE("The refinement stride follows measured passes, not one slow frame", "[wall][refine]") {
  const double budget = 40.0;
  // Nothing measured yet, or passes within the budget: the same stride.
  CHECK(next_refine_stride(5, {}, 0, false, budget) == 5);
  CHECK(next_refine_stride(5, {30.0, 33.0, 35.0, 31.0}, 4, false, budget) == 5);
  // One slow frame (but under twice the budget) is noise: no restart.
  CHECK(next_refine_stride(5, {30.0, 70.0}, 2, false, budget) == 5);
  CHECK(next_refine_stride(5, {30.0, 70.0, 32.0}, 3, false, budget) == 5);
  // Three passes whose median is over 1.15 x the budget: finer, so the pass
  // scaled by its rays fits 0.9 x the budget: 5 * sqrt(60 / 36) = 6.45 -> 7.
  CHECK(next_refine_stride(5, {58.0, 61.0, 60.0}, 3, false, budget) == 7);
  // One pass over twice the budget: at once, and never past the finest.
  CHECK(next_refine_stride(5, {90.0}, 1, false, budget) == 8);
  CHECK(next_refine_stride(8, {90.0, 95.0, 99.0}, 3, false, budget) == 8);
  CHECK(next_refine_stride(3, {47.0, 47.0, 47.0}, 3, false, budget) == 4);  // 3 * sqrt(47 / 36) = 3.4
  // Well within the budget early in a stride: coarser by one, when the
  // coarser pass (scaled by 25 / 16 here) fits 0.9 x the budget ...
  CHECK(next_refine_stride(5, {20.0}, 1, false, budget) == 4);
  CHECK(next_refine_stride(5, {24.0}, 1, false, budget) == 5);  // 37.5 ms > 36 ms
  // ... but not late in a stride, not after the rest went finer, not below 1.
  CHECK(next_refine_stride(5, {20.0, 20.0, 20.0, 20.0}, 4, false, budget) == 5);
  CHECK(next_refine_stride(5, {20.0}, 1, true, budget) == 5);
  CHECK(next_refine_stride(1, {1.0}, 1, false, budget) == 1);
}
