// The live frame-budget controller in `voltune-head run` (issue 15.2), end to
// end on a 2-node wall: a budget no setting can meet moves every controller
// off the session's own setting, and for the voltune controller a budget
// every setting meets brings it back to the finest. Budgets far outside what
// any frame takes, so no assert depends on how fast the machine is.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "common/record_store.hpp"
#include "head/wall/run_command.hpp"
#include "head/wall/run_control.hpp"
#include "head/wall/session_script.hpp"
#include "tests/wall/wall_fixture.hpp"

using namespace voltune;
using namespace voltune::test;

namespace {

nlohmann::json control_script(const std::string& controller) {
  auto j = nlohmann::json::parse(R"({
    "volume": "jet:96x48x48", "transfer_function": "jet", "camera": "orbit:20,10,0.6", "budget_ms": 0.001,
    "steps": [{"name": "tight", "camera_path": ["orbit:20,10,0.6", "orbit:40,10,0.6"], "frames": 4},
              {"name": "loose", "budget_ms": 1e6, "camera": "orbit:40,10,0.6", "frames": 5}]})");
  j["controller"] = controller;
  return j;
}

}  // namespace

TEST_CASE("A run with budget_ms changes the setting under each controller", "[wall][control]") {
  TestWall w(2, 96, 72, 12);
  w.start_daemons();
  // One wall, three heads in a row (the daemons start once).
  for (const std::string name : {"voltune", "vtk", "dfr"}) {
    {
      INFO("controller " << name);
      auto script = session_script_from_json(control_script(name), "script");
      REQUIRE(script);
      RunOptions options;
      options.out_dir = w.dir + "/run-" + name;
      options.join_timeout = std::chrono::milliseconds(60'000);
      REQUIRE(run_session(w.wall, *script, options) == 0);
      auto read = read_records(options.out_dir + "/metrics.jsonl");
      REQUIRE(read);
      const auto& records = read->records;
      REQUIRE(records.size() == 2u * 9u);
      const RenderParams base = script->params;
      // Frame 1 renders the session's own setting; by frame 4 the tight budget moved it.
      for (const auto& r : records) {
        INFO(r.node << " frame " << r.frame_id << ": " << control_label(r.params, {}));
        if (r.frame_id == 1) CHECK(r.params == base);
        if (r.frame_id == 4) CHECK((r.params.sample_dist > base.sample_dist || r.params.image_factor > base.image_factor));
        if (r.frame_id == 9 && name == "voltune") {
          CHECK(r.params.sample_dist == 0.5);
          CHECK(r.params.image_factor == 1.0);
        }
      }
      std::ifstream in(options.out_dir + "/summary.json");
      const auto summary = nlohmann::json::parse(in);
      const auto& control = summary["control"];
      CHECK(control["controller"] == name);
      CHECK(control["frames"] == 9);
      CHECK(control["budget_ms"] == nlohmann::json::array({0.001, 1e6}));
      CHECK(control["switches"].get<int>() >= 1);
      CHECK(summary["steps"][0]["control"]["frames"] == 4);
      CHECK(summary["steps"][0]["control"]["within_15pct"] == 0.0);
    }
  }
  CHECK_FALSE(w.validation_reported());
}

TEST_CASE("Budget and controller fields are checked and named", "[wall][control]") {
  auto bad = [](nlohmann::json j) {
    auto s = session_script_from_json(j, "s.json");
    REQUIRE_FALSE(s);
    return s.error().message;
  };
  nlohmann::json j = control_script("voltune");
  j["controller"] = "vtkk";
  CHECK_THAT(bad(j), Catch::Contains("s.json.controller: 'vtkk' is not a controller"));
  j = control_script("voltune");
  j["budget_ms"] = -5;
  CHECK_THAT(bad(j), Catch::Contains("s.json.budget_ms: must be a number of milliseconds in (0, 1e7]"));
  j = control_script("voltune");
  j["steps"][1]["budget_ms"] = "fast";
  CHECK_THAT(bad(j), Catch::Contains("s.json.steps[1].budget_ms: must be a number"));
  j = control_script("voltune");
  j["controller_toggles"] = {"ert", "shadng"};
  CHECK_THAT(bad(j), Catch::Contains("s.json.controller_toggles[1]: not a toggle"));
  j = control_script("voltune");
  j["steps"][0]["capture_reference"] = "always";
  CHECK_THAT(bad(j), Catch::Contains("s.json.steps[0].capture_reference: must be true, false or \"every_frame\""));
  j["steps"][0]["capture_reference"] = "every_frame";
  auto ok = session_script_from_json(j, "s.json");
  REQUIRE(ok);
  CHECK(ok->steps[0].reference_every_frame);
  CHECK(ok->steps[1].budget_ms == 1e6);

  // --controller without any budget, and a bad --budget-ms.
  nlohmann::json plain = control_script("voltune");
  plain.erase("budget_ms");
  plain["steps"][1].erase("budget_ms");
  auto script = session_script_from_json(plain, "s.json");
  REQUIRE(script);
  WallConfig wall;
  wall.nodes.resize(2);
  auto c = RunControl::create(*script, wall, std::nullopt, "dfr");
  REQUIRE_FALSE(c);
  CHECK_THAT(c.error().message, Catch::Contains("--controller dfr: needs a budget"));
  c = RunControl::create(*script, wall, 0.0, "");
  REQUIRE_FALSE(c);
  CHECK_THAT(c.error().message, Catch::Contains("--budget-ms"));
  c = RunControl::create(*script, wall, std::nullopt, "");
  REQUIRE(c);
  CHECK(c.value() == nullptr);  // no budget: no controller
  c = RunControl::create(*script, wall, 80.0, "vtk");
  REQUIRE(c);
  REQUIRE(c.value() != nullptr);
  CHECK(c.value()->kind() == ControllerKind::Vtk);
}
