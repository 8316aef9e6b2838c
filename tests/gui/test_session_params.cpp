// Session-script and GUI-script parameter overrides for the lever parameters
// (head/session_script.cpp apply_params).
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "head/wall/session_script.hpp"

using namespace voltune;

TEST_CASE("Parameter overrides set essGrid and gradients, and name bad values", "[gui.script]") {
  RenderParams base;
  auto p = apply_params(base, nlohmann::json{{"essGrid", false}, {"gradients", "central"}}, "step 2.params");
  REQUIRE(p.ok());
  CHECK_FALSE(p->ess_grid);
  CHECK(p->gradients == GradientSource::Central);
  auto bad = apply_params(base, nlohmann::json{{"gradients", "sobel"}}, "step 2.params");
  REQUIRE_FALSE(bad.ok());
  CHECK_THAT(bad.error().message, Catch::Contains("step 2.params.gradients") && Catch::Contains("sobel"));
  auto not_bool = apply_params(base, nlohmann::json{{"essGrid", "yes"}}, "step 2.params");
  REQUIRE_FALSE(not_bool.ok());
  CHECK_THAT(not_bool.error().message, Catch::Contains("step 2.params.essGrid"));
}
