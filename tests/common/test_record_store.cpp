#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "common/record_store.hpp"

using namespace voltune;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// A fresh folder under the system temp folder, removed at the end of the test.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("voltune-" + name + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

MetricRecord record(std::uint64_t frame_id) {
  MetricRecord r;
  r.frame_id = frame_id;
  r.device = "llvmpipe";
  r.frame_ms = 3.0 + static_cast<double>(frame_id);
  r.samples = 1000 * frame_id;
  return r;
}

// Everything set, with awkward text in the string fields.
MetricRecord populated() {
  MetricRecord r = record(9);
  r.node = "wall,\"left\" 1";
  r.gpu_start_ns = 5;
  r.gpu_end_ns = 6;
  r.subgroup_size = 32;
  r.variant = "plain";
  r.variant_notes = {"ess off", "adaptive off"};
  r.volume = "jet:64";
  r.transfer_function = "bone";
  r.view = {100, 50, {0, 0, 50, 50}};
  r.lowres = {100, 50, 0, 0, 50, 50};
  r.time_ms = 1.25;
  r.upscale_ms = 0.0;
  r.util = 50.0;
  r.util_source = "cpu";
  r.rays = std::numeric_limits<std::uint64_t>::max();
  r.non_empty = 1;
  r.ert_rays = 2;
  r.ert_percent = 0.1;
  r.td = 3;
  r.iterations = 4;
  r.psnr = std::numeric_limits<double>::infinity();
  r.mssim = 1.0;
  r.ssim = 1.0;
  r.mssim_scales = 5;
  r.reference = "ref:1";
  r.reference_ms = 10.0;
  r.frames = 3;
  r.frame_ms_min = 1.0;
  r.frame_ms_max = 2.0;
  r.time_ms_min = 1.0;
  r.time_ms_max = 2.0;
  r.predicted_ms = 13.5;
  r.refine_pass = 2;
  r.refine_passes = 9;
  r.tf_fingerprint = "0123456789abcdef";
  r.reference_tf = "0123456789abcdef";
  return r;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream s(text);
  for (std::string line; std::getline(s, line);) lines.push_back(line);
  return lines;
}

void append_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::app);
  out << text;
}

// Splits one CSV line (no line breaks inside cells) per RFC 4180, unquoting.
std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      cells.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  return cells;
}

std::size_t column(const std::string& name) {
  const auto columns = csv_columns();
  const auto it = std::find(columns.begin(), columns.end(), name);
  REQUIRE(it != columns.end());
  return static_cast<std::size_t>(it - columns.begin());
}

}  // namespace

TEST_CASE("JSON Lines: records append one a line and read back", "[common.record]") {
  TempDir dir("records-basic");
  const std::string path = dir.file("sub/folder/metrics.jsonl");  // parents created
  {
    auto writer = RecordWriter::open(path);
    REQUIRE(writer.ok());
    CHECK(writer->path() == path);
    REQUIRE(writer->append(populated()).ok());
    REQUIRE(writer->append(record(2)).ok());
  }
  {  // reopening a clean file adds no empty line
    auto writer = RecordWriter::open(path);
    REQUIRE(writer.ok());
    REQUIRE(writer->append(record(3)).ok());
  }
  const auto lines = lines_of(read_text(path));
  REQUIRE(lines.size() == 3);
  for (const auto& line : lines) CHECK(json::parse(line).is_object());

  const auto read = read_records(path);
  REQUIRE(read.ok());
  CHECK(read->skipped.empty());
  REQUIRE(read->records.size() == 3);
  CHECK(to_json(read->records[0]) == to_json(populated()));
  CHECK(read->records[1].frame_id == 2);
  CHECK(read->records[2].frame_id == 3);
}

TEST_CASE("JSON Lines: a crash's partial line is skipped, not fatal", "[common.record]") {
  TempDir dir("records-crash");
  const std::string path = dir.file("metrics.jsonl");
  {
    auto writer = RecordWriter::open(path);
    REQUIRE(writer.ok());
    for (std::uint64_t id = 1; id <= 3; ++id) REQUIRE(writer->append(record(id)).ok());
  }
  // The crash: half a record and no newline.
  const std::string line = to_json(record(99)).dump();
  append_text(path, line.substr(0, line.size() / 2));
  {
    auto writer = RecordWriter::open(path);
    REQUIRE(writer.ok());
    REQUIRE(writer->append(record(4)).ok());
  }
  const auto lines = lines_of(read_text(path));
  REQUIRE(lines.size() == 5);
  CHECK(lines[3] == line.substr(0, line.size() / 2));

  const auto read = read_records(path);
  REQUIRE(read.ok());
  REQUIRE(read->records.size() == 4);
  for (std::uint64_t i = 0; i < 4; ++i) CHECK(read->records[i].frame_id == i + 1);
  REQUIRE(read->skipped.size() == 1);
  INFO(read->skipped[0]);
  CHECK(read->skipped[0].rfind(path + ":4: not valid JSON", 0) == 0);
}

TEST_CASE("JSON Lines: bad lines in the middle are reported with their line", "[common.record]") {
  TempDir dir("records-garbage");
  const std::string path = dir.file("metrics.jsonl");
  json missing = to_json(record(5));
  missing.erase("samples");
  append_text(path, to_json(record(1)).dump() + "\n" +    // 1
                        "garbage {\n" +                     // 2
                        to_json(record(2)).dump() + "\n" +  // 3
                        "\n   \n" +                         // 4, 5: empty, ignored
                        missing.dump() + "\n" +             // 6
                        "[1, 2]\r\n" +                      // 7
                        to_json(record(3)).dump() + "\r\n");  // 8, CRLF is fine
  const auto read = read_records(path);
  REQUIRE(read.ok());
  REQUIRE(read->records.size() == 3);
  CHECK(read->records[2].frame_id == 3);
  REQUIRE(read->skipped.size() == 3);
  CHECK(read->skipped[0].rfind(path + ":2: not valid JSON", 0) == 0);
  CHECK(read->skipped[1] == path + ":6: samples: missing");
  CHECK(read->skipped[2] == path + ":7: a metric record must be a JSON object");
}

TEST_CASE("JSON Lines: very long lines and odd strings", "[common.record]") {
  TempDir dir("records-long");
  const std::string path = dir.file("metrics.jsonl");
  MetricRecord r = record(1);
  r.variant_notes.assign(4, std::string(300'000, 'x'));
  r.node = "line\nbreak \"quoted\" \xc3\xa9";
  {
    auto writer = RecordWriter::open(path);
    REQUIRE(writer.ok());
    REQUIRE(writer->append(r).ok());
    REQUIRE(writer->append_json(json{{"not", "a record"}}).ok());
  }
  REQUIRE(lines_of(read_text(path)).size() == 2);
  const auto read = read_records(path);
  REQUIRE(read.ok());
  REQUIRE(read->records.size() == 1);
  CHECK(read->records[0].variant_notes == r.variant_notes);
  CHECK(read->records[0].node == r.node);
  REQUIRE(read->skipped.size() == 1);
  CHECK(read->skipped[0] == path + ":2: missing field 'record_version'");
}

TEST_CASE("JSON Lines: open and read failures name the path", "[common.record]") {
  TempDir dir("records-fail");
  const std::string missing = dir.file("nope.jsonl");
  const auto read = read_records(missing);
  REQUIRE_FALSE(read.ok());
  CHECK(read.error().message.find(missing) != std::string::npos);

  const std::string blocker = dir.file("file");
  append_text(blocker, "x");
  const std::string under_file = blocker + "/metrics.jsonl";
  const auto writer = RecordWriter::open(under_file);
  REQUIRE_FALSE(writer.ok());
  CHECK(writer.error().message.find(under_file) != std::string::npos);
  const auto csv = write_csv(blocker + "/metrics.csv", {record(1)});
  REQUIRE_FALSE(csv.ok());
  CHECK(csv.error().message.find(blocker + "/metrics.csv") != std::string::npos);
}

TEST_CASE("CSV columns cover every field once", "[common.record]") {
  const auto columns = csv_columns();
  CHECK(std::set<std::string>(columns.begin(), columns.end()).size() == columns.size());
  CHECK(columns.front() == "record_version");
  // v1's columns end with time_ms_max; parameters added since follow it.
  const auto v1_end = std::find(columns.begin(), columns.end(), "time_ms_max");
  REQUIRE(v1_end != columns.end());
  // Then the parameters added since, predicted_ms, refine_pass(es), then the reference TF fields (the last added).
  CHECK(std::all_of(v1_end + 1, columns.end() - 6, [](const std::string& c) { return c.rfind("params.", 0) == 0; }));
  CHECK(columns.end()[-7] == "params.preintegrated");
  CHECK(columns.end()[-6] == "predicted_ms");
  CHECK(columns.end()[-5] == "refine_pass");
  CHECK(columns.end()[-4] == "refine_passes");
  CHECK(columns.end()[-3] == "tf_fingerprint");
  CHECK(columns.end()[-2] == "reference_tf");
  CHECK(columns.back() == "reference_pending");
  // One column per leaf of the JSON, less the constant clock; the notes are one cell.
  json flat = to_json(populated());
  flat.erase("clock");
  flat["variant_notes"] = "joined";
  CHECK(flat.flatten().size() == columns.size());
}

TEST_CASE("CSV: header, quoting, infinities and empty cells", "[common.record]") {
  TempDir dir("records-csv");
  const std::string path = dir.file("out/metrics.csv");
  const MetricRecord full = populated();
  const MetricRecord minimal;
  REQUIRE(write_csv(path, {full, minimal}).ok());
  CHECK_FALSE(fs::exists(path + ".tmp"));

  const std::string text = read_text(path);
  const auto lines = lines_of(text);
  REQUIRE(lines.size() == 3);
  const auto columns = csv_columns();
  std::string header;
  for (const auto& c : columns) header += (header.empty() ? "" : ",") + c;
  CHECK(lines[0] == header);

  // The node `wall,"left" 1` is quoted with its quotes doubled.
  CHECK(lines[1].find(",\"wall,\"\"left\"\" 1\",") != std::string::npos);

  const auto row = csv_cells(lines[1]);
  const auto empty_row = csv_cells(lines[2]);
  REQUIRE(row.size() == columns.size());
  REQUIRE(empty_row.size() == columns.size());
  for (std::size_t i = 0; i < columns.size(); ++i) {
    INFO(columns[i]);
    CHECK_FALSE(row[i].empty());  // every field of `full` is set: every pointer finds its value
  }
  CHECK(row[column("node")] == full.node);
  CHECK(row[column("psnr")] == "inf");
  CHECK(row[column("rays")] == "18446744073709551615");
  CHECK(row[column("variant_notes")] == "ess off; adaptive off");
  CHECK(row[column("params.ert")] == "true");
  CHECK(row[column("params.sampleDist")] == "0.5");
  CHECK(row[column("frame_ms")] == "12.0");  // integral doubles keep a ".0"
  CHECK(row[column("ert_percent")] == "0.1");  // shortest round-trip text
  CHECK(row[column("camera.eye.y")] == "-1.0");
  CHECK(row[column("camera.up.z")] == "1.0");
  CHECK(row[column("wall.width")] == "100");
  CHECK(row[column("tile.height")] == "50");
  CHECK(row[column("lowres.grid_height")] == "50");
  CHECK(row[column("params.background.b")] == "0.0");
  CHECK(row[column("params.lighting.shininess")] == "32.0");
  CHECK(row[column("breakdown.present_ms")] == "0.0");
  CHECK(row[column("util_source")] == "cpu");
  CHECK(row[column("predicted_ms")] == "13.5");

  for (const char* absent : {"gpu_start_ns", "time_ms", "util", "samples", "psnr", "mssim_scales",
                             "reference", "frame_ms_min", "time_ms_max", "variant_notes", "predicted_ms"}) {
    INFO(absent);
    CHECK(empty_row[column(absent)].empty());
  }
  CHECK(empty_row[column("node")] == "local");
  CHECK(empty_row[column("frames")] == "1");

  // Doubles read back exactly.
  MetricRecord precise;
  precise.frame_ms = 0.1 + 0.2;
  precise.time_ms = 1e-300;
  REQUIRE(write_csv(path, {precise}).ok());
  const auto cells = csv_cells(lines_of(read_text(path))[1]);
  CHECK(std::strtod(cells[column("frame_ms")].c_str(), nullptr) == precise.frame_ms);
  CHECK(std::strtod(cells[column("time_ms")].c_str(), nullptr) == *precise.time_ms);
}
