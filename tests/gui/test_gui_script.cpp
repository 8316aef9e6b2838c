// GUI scripts (--script): strict parsing, order by frame.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "head/gui/gui_script.hpp"

using namespace voltune::gui;
using nlohmann::json;

TEST_CASE("A GUI script parses every action kind and sorts by frame", "[gui.script]") {
  const json j = json::parse(R"([
    {"frame": 4, "brush": {"axis": "time_ms", "range": [0.2, 0.8]}, "aggregation": "global",
     "colour": "chronological", "export_csv": "out/sel.csv", "export_plot": "out/plot.png"},
    {"frame": 0, "params": {"sampleDist": 1, "imageFactor": 2}, "tf": "jet", "history": 5},
    {"frame": 2, "camera": "orbit:40,20,0.6", "capture_reference": true, "bookmark": "a", "recall": "a"},
    {"frame": 2, "clear": true, "clear_brushes": true}
  ])");
  auto s = gui_script_from_json(j, "s.json");
  REQUIRE(s);
  REQUIRE(s->size() == 4);
  CHECK((*s)[0].frame == 0);
  CHECK((*s)[0].params["sampleDist"] == 1);
  CHECK((*s)[0].history == std::size_t{5});
  CHECK((*s)[1].frame == 2);
  CHECK((*s)[1].camera->azimuth == 40.0);
  CHECK((*s)[1].capture_reference);
  CHECK((*s)[2].clear);  // same frame: file order kept
  CHECK((*s)[3].brush->axis == "time_ms");
  CHECK((*s)[3].brush->t1 == 0.8);
  CHECK(*(*s)[3].colour == "chronological");
}

TEST_CASE("Bad GUI script actions are errors naming the action and key", "[gui.script]") {
  const auto err = [](const char* text) {
    auto s = gui_script_from_json(json::parse(text), "s.json");
    REQUIRE_FALSE(s);
    return s.error().message;
  };
  CHECK_THAT(err(R"({"frame": 0})"), Catch::Contains("list"));
  CHECK_THAT(err(R"([{"camera": "orbit:1,2"}])"), Catch::Contains("actions[0].frame"));
  CHECK_THAT(err(R"([{"frame": 0, "zoom": 2}])"), Catch::Contains("unknown key 'zoom'"));
  CHECK_THAT(err(R"([{"frame": 0, "camera": "left"}])"), Catch::Contains("camera"));
  CHECK_THAT(err(R"([{"frame": 0, "params": {"sampleDist": -1}}])"), Catch::Contains("sampleDist"));
  CHECK_THAT(err(R"([{"frame": 0, "brush": {"axis": "nope", "range": [0, 1]}}])"), Catch::Contains("no axis 'nope'"));
  CHECK_THAT(err(R"([{"frame": 0, "aggregation": "mean"}])"), Catch::Contains("aggregation"));
  CHECK_THAT(err(R"([{"frame": 0, "tf": "no-such-preset"}])"), Catch::Contains("tf"));
  CHECK_THAT(err(R"([{"frame": 0, "tune_budget": 0}])"), Catch::Contains("actions[0].tune_budget: a budget in ms"));
  CHECK_THAT(err(R"([{"frame": 0, "tune_budget": "fast"}])"), Catch::Contains("tune_budget"));
  CHECK_THAT(err(R"([{"frame": 0, "refine_at_rest": 1}])"), Catch::Contains("actions[0].refine_at_rest: true or false"));
}

TEST_CASE("GUI script actions for tune to budget and refinement at rest", "[gui.script]") {
  auto s = gui_script_from_json(json::parse(R"([{"frame": 2, "tune_budget": 45.5, "refine_at_rest": false}])"), "s.json");
  REQUIRE(s);
  REQUIRE(s->size() == 1);
  CHECK((*s)[0].tune_budget == 45.5);
  CHECK((*s)[0].refine_at_rest == false);
}
