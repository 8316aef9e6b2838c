// GUI script actions of the plot's modes at scale (issue 16.2): density and
// node_bands, parsed strictly.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "head/gui/gui_script.hpp"

using namespace voltune::gui;
using nlohmann::json;

TEST_CASE("GUI scripts take the density mode and the node bands", "[gui.script]") {
  auto s = gui_script_from_json(json::parse(R"([{"frame": 1, "density": "on", "node_bands": false},
                                                {"frame": 3, "density": "auto"}])"), "s.json");
  REQUIRE(s);
  REQUIRE(s->size() == 2);
  CHECK(*(*s)[0].density == "on");
  CHECK((*s)[0].node_bands == false);
  CHECK(*(*s)[1].density == "auto");
  CHECK_FALSE((*s)[1].node_bands.has_value());
  const auto err = [](const char* text) {
    auto r = gui_script_from_json(json::parse(text), "s.json");
    REQUIRE_FALSE(r);
    return r.error().message;
  };
  CHECK_THAT(err(R"([{"frame": 0, "density": "always"}])"), Catch::Contains("density: 'auto', 'on' or 'off'"));
  CHECK_THAT(err(R"([{"frame": 0, "density": true}])"), Catch::Contains("density"));
  CHECK_THAT(err(R"([{"frame": 0, "node_bands": "yes"}])"), Catch::Contains("node_bands"));
}

TEST_CASE("GUI scripts toggle the plot's refinement passes", "[gui.script]") {
  auto s = gui_script_from_json(json::parse(R"([{"frame": 2, "refinement_passes": true},
                                                {"frame": 5, "refinement_passes": false}])"), "s.json");
  REQUIRE(s);
  REQUIRE(s->size() == 2);
  CHECK((*s)[0].refinement_passes == true);
  CHECK((*s)[1].refinement_passes == false);
  auto bad = gui_script_from_json(json::parse(R"([{"frame": 0, "refinement_passes": "on"}])"), "s.json");
  REQUIRE_FALSE(bad);
  CHECK_THAT(bad.error().message, Catch::Contains("refinement_passes: expected true or false"));
}
