// A sweep's records from before the render-parameter table give the same
// sweep.csv, column for column and value for value.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/record_store.hpp"
#include "head/study/sweep_data.hpp"
#include "head/study/sweep_views.hpp"

using namespace voltune;
using namespace voltune::sweep;

namespace {

const std::string kFixtures = std::string(VOLTUNE_TEST_DATA) + "/records-v1";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("A sweep's v1 records give the same sweep.csv", "[head.sweep]") {
  // As recorded: --sample-dist 0.5,1 --image-factor 1 --toggle essGrid on local-2x1.
  auto views = load_views_config(kFixtures + "/sweep-views.json");
  REQUIRE(views.ok());
  views->params.opacity_table = false;  // recorded before the opacity table existed
  Grid grid;
  grid.sample_dists = {0.5, 1.0};
  grid.image_factors = {1.0};
  REQUIRE(parse_toggles("essGrid", "--toggle").ok());
  grid.toggles = *parse_toggles("essGrid", "--toggle");
  auto plan = make_plan(*views, grid, {"left", "right"});
  REQUIRE(plan.ok());
  auto records = read_records(kFixtures + "/sweep-metrics.jsonl");
  REQUIRE(records.ok());
  const Indexed have = index_frames(*plan, records->records);
  const Table table = make_table(*plan, have);
  const std::string out = (std::filesystem::temp_directory_path() / "voltune_sweep_fixture.csv").string();
  REQUIRE(write_table_csv(out, *plan, table).ok());
  // Column for column, then the toggles added since (opacityTable and
  // preintegrated: 0, as those frames rendered).
  std::stringstream now(slurp(out)), then(slurp(kFixtures + "/sweep.csv"));
  std::string a, b;
  std::size_t lines = 0;
  for (; std::getline(then, b); ++lines) {
    REQUIRE(std::getline(now, a));
    CHECK(a == b + (lines == 0 ? ",opacityTable,preintegrated" : ",0,0"));
  }
  CHECK_FALSE(std::getline(now, a));
  CHECK(lines > 1);
  std::filesystem::remove(out);
}
