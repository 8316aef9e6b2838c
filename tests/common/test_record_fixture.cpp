// Records written before the render-parameter table (record v1, kept in
// tests/data/records-v1/) still load, write back the same JSON keys and
// values, and export to the same CSV, column for column.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/record_store.hpp"

using namespace voltune;

namespace {

const std::string kFixtures = std::string(VOLTUNE_TEST_DATA) + "/records-v1";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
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
      CHECK(to_json(read->records[i]) == nlohmann::json::parse(line));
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
  CHECK(slurp(out) == slurp(kFixtures + "/wall-session.csv"));
  std::filesystem::remove(out);
}
