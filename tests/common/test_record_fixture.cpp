// Records written before the render-parameter table (record v1, kept in
// tests/data/records-v1/) still load, write back the same JSON keys and
// values, and export to the same CSV, column for column. Parameters added
// since come back with the value those frames rendered with (the table's
// `absent`), in JSON and at the end of each CSV line.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/record_store.hpp"
#include "common/render_params.hpp"

using namespace voltune;

namespace {

const std::string kFixtures = std::string(VOLTUNE_TEST_DATA) + "/records-v1";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The line as read back: the keys it lacks that the table added since, with
// the value a full object without them means.
nlohmann::json with_later_params(nlohmann::json j) {
  for (const auto& row : render_param_table()) {
    const std::string key(row.key);
    if (row.required || key.find('.') != std::string::npos || j["params"].contains(key)) continue;
    RenderParams p;
    if (row.absent) row.set(p, 0, *row.absent);
    j["params"][key] = p.to_json()[key];
  }
  // Fields added to the record since: written as null when absent.
  if (!j.contains("predicted_ms")) j["predicted_ms"] = nullptr;
  if (!j.contains("refine_pass")) j["refine_pass"] = nullptr;
  if (!j.contains("refine_passes")) j["refine_passes"] = nullptr;
  // The reference TF fields: empty, and not pending.
  if (!j.contains("tf_fingerprint")) j["tf_fingerprint"] = "";
  if (!j.contains("reference_tf")) j["reference_tf"] = "";
  if (!j.contains("reference_pending")) j["reference_pending"] = false;
  return j;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string line; std::getline(s, line);) out.push_back(line);
  return out;
}

// Each line of `now` is the same line of `then`, then only the columns added since.
void check_v1_prefix(const std::string& now, const std::string& then, const std::string& added_header) {
  const auto a = lines_of(now), b = lines_of(then);
  REQUIRE(a.size() == b.size());
  REQUIRE(!a.empty());
  CHECK(a[0] == b[0] + added_header);
  for (std::size_t i = 1; i < a.size(); ++i) {
    INFO("line " << i + 1);
    CHECK(a[i].substr(0, b[i].size()) == b[i]);
    CHECK(std::count(a[i].begin() + static_cast<std::ptrdiff_t>(b[i].size()), a[i].end(), ',') ==
          std::count(added_header.begin(), added_header.end(), ','));
  }
}

}  // namespace

TEST_CASE("Record v1 files from before the parameter table load and write back the same JSON", "[common.record]") {
  for (const char* name : {"wall-session.jsonl", "render.jsonl", "sweep-metrics.jsonl"}) {
    INFO(name);
    const std::string path = kFixtures + "/" + name;
    auto read = read_records(path);
    REQUIRE(read.ok());
    CHECK(read->skipped.empty());
    std::ifstream in(path);
    std::string line;
    std::size_t i = 0;
    while (std::getline(in, line)) {
      REQUIRE(i < read->records.size());
      // Every key and value as written then (doubles round-trip exactly).
      CHECK(to_json(read->records[i]) == with_later_params(nlohmann::json::parse(line)));
      // The frames rendered with the per-sample opacity formula.
      CHECK_FALSE(read->records[i].params.opacity_table);
      ++i;
    }
    CHECK(i == read->records.size());
    CHECK(i > 0);
  }
}

TEST_CASE("Record v1 files export to the CSV they exported to then", "[common.record]") {
  auto read = read_records(kFixtures + "/wall-session.jsonl");
  REQUIRE(read.ok());
  const std::string out = (std::filesystem::temp_directory_path() / "voltune_fixture.csv").string();
  REQUIRE(write_csv(out, read->records).ok());
  check_v1_prefix(slurp(out), slurp(kFixtures + "/wall-session.csv"), ",params.opacityTable,params.preintegrated,predicted_ms,refine_pass,refine_passes,"
                   "tf_fingerprint,reference_tf,reference_pending");
  // the v1 frames' opacityTable, preintegrated, no prediction or refinement pass, no reference TF, not pending
  CHECK(slurp(out).find(",false,false,,,,,,false\n") != std::string::npos);
  std::filesystem::remove(out);
}
