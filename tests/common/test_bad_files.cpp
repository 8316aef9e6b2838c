// Bad files (issue 12, docs/robustness.md "Bad files"): every loader and
// JSON-file reader refuses hostile input with an Error that names the file,
// in bounded memory and time. The probe table is shared with the sanitizer
// build (tests/probe/), which runs the same files under ASan + UBSan.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "../probe/bad_files.hpp"
#include "common/strict_json.hpp"
#include "common/volume_io.hpp"
#include "volume_test_util.hpp"

using namespace voltune;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// Peak RSS growth allowed for one refused file: a bad file must cost what
// reading its header costs, never what the header claims. 64 MiB covers the
// largest read here (a 16 MiB JSON file) several times over.
constexpr long kRssSlackKiB = 64 * 1024;
constexpr double kMaxSeconds = 5.0;  // each load takes milliseconds; generous for a loaded CI machine

void check_probes(const std::vector<probe::Probe>& probes) {
  test::TempDir dir;
  const bool report = std::getenv("VOLTUNE_PROBE_REPORT") != nullptr;
  for (const auto& p : probes) {
    const probe::Outcome out = probe::run_isolated(p, dir.file(""));
    INFO(p.name << " -> " << out.message);
    CHECK(out.completed);  // no abort, crash or escaped exception in the child
    if (!out.completed) {
      INFO("wait status " << out.wait_status);
      continue;
    }
    CHECK_FALSE(out.loaded);
    CHECK(test::contains(out.message, p.expected));
    if (!p.file.empty()) CHECK(test::contains(out.message, p.file));
    CHECK(out.rss_growth_kib <= kRssSlackKiB + static_cast<long>(out.bytes_on_disk / 1024));
    CHECK(out.seconds < kMaxSeconds);
    if (report) {
      std::printf("| %s | %s | %.1f ms | %ld KiB |\n", p.name.c_str(), out.message.c_str(), out.seconds * 1e3,
                  out.rss_growth_kib);
    }
  }
}

}  // namespace

TEST_CASE("Bad volume files are refused before anything large is allocated", "[common.volume][robust]") {
  check_probes(probe::volume_probes());
}

TEST_CASE("Bad JSON files are refused: directories, deep nesting, duplicate keys, wrong types",
          "[common.json][robust]") {
  check_probes(probe::json_probes());
}

TEST_CASE("The probe harness sees crashes and accepted files", "[common.json][robust]") {
  test::TempDir dir;
  // A load that aborts must not look like a refusal.
  const probe::Probe aborts{"aborts", "", "", nullptr, [](const std::string&) -> std::optional<std::string> {
                              std::abort();
                            }};
  const auto crashed = probe::run_isolated(aborts, dir.file(""));
  CHECK_FALSE(crashed.completed);
  CHECK(WIFSIGNALED(crashed.wait_status));
  // A good file loads, in the child, and its memory is measured: 40 MiB is
  // above glibc's largest mmap threshold, so the voxels are fresh pages.
  const probe::Probe good{"good raw", "g.raw", "",
                          [](const fs::path& d) {
                            probe::write_text(d / "g.raw", std::string(40 << 20, '\x07'));
                            probe::write_text(d / "g.raw.json", R"({"dims": [1024, 1024, 40], "type": "uint8"})");
                          },
                          [](const std::string& f) { return probe::volume(f); }};
  const auto loaded = probe::run_isolated(good, dir.file(""));
  CHECK(loaded.completed);
  CHECK(loaded.loaded);
  CHECK(loaded.rss_growth_kib >= 39 * 1024);
}

TEST_CASE("parse_json_text finds duplicate keys per object, with lines", "[common.json]") {
  const auto error = [](const std::string& text) {
    auto j = parse_json_text(text, "t.json");
    return j ? std::string() : j.error().message;
  };
  CHECK(error(R"({"a": 1, "b": {"a": 2}, "c": [{"a": 1}, {"a": 2}]})").empty());  // same key, other objects
  CHECK(error("{\"a\": 1,\n\"b\": {\"x\": 1,\n \"x\": 2}}") == "t.json: line 3: duplicate key 'x'");
  CHECK(error(R"({"a": "{\"a\": [\"a\"", "b": "]}}"})").empty());  // brackets and quotes inside strings
  CHECK(error(R"({"a\"b": 1, "a\"b": 2})") == "t.json: line 1: duplicate key 'a\"b'");
  CHECK(error(R"({"\u00e9": 1, "é": 2})") == "t.json: line 1: duplicate key 'é'");  // decoded before comparing
  CHECK(error(R"([{"k": 1}, {"k": 1, "k": 2}])") == "t.json: line 1: duplicate key 'k'");
  // The first problem found by the parser wins over a later duplicate.
  CHECK(test::contains(error("{\"a\": 1, \"a\": 2, }"), "t.json: not valid JSON: line 1"));
  CHECK(test::contains(error(""), "t.json: not valid JSON: line 1, column 1"));
  CHECK(test::contains(error("[1e400]"), "number overflow"));
}

TEST_CASE("parse_json_text limits nesting before building anything", "[common.json]") {
  const auto nested = [](std::size_t depth) { return std::string(depth, '[') + std::string(depth, ']'); };
  CHECK(parse_json_text(nested(64), "t").ok());
  auto deep = parse_json_text(nested(65), "t");
  REQUIRE_FALSE(deep.ok());
  CHECK(deep.error().message == "t: line 1: nested deeper than 64 levels");
  CHECK(parse_json_text(nested(8), "t", JsonLimits{1024, 8}).ok());
  CHECK_FALSE(parse_json_text(nested(9), "t", JsonLimits{1024, 8}).ok());
  auto big = parse_json_text(std::string(2000, ' ') + "1", "t", JsonLimits{1024, 8});
  REQUIRE_FALSE(big.ok());
  CHECK(test::contains(big.error().message, "2001 bytes is more than the 1024"));
  // A line number past the first line.
  auto later = parse_json_text("{\"a\":\n\n" + nested(100) + "}", "t");
  REQUIRE_FALSE(later.ok());
  CHECK(later.error().message == "t: line 3: nested deeper than 64 levels");
}

TEST_CASE("json_excerpt is short and safe on any depth", "[common.json]") {
  CHECK(json_excerpt(json(12)) == "12");
  CHECK(json_excerpt(json{{"a", 1}, {"b", {1, 2}}}) == R"({"a":1,"b":[1,2]})");
  CHECK(json_excerpt(json(std::string(100, 'x'))) == "\"" + std::string(36, 'x') + "...");
  CHECK(json_excerpt(json::array()) == "[]");
  // Built in memory (a parsed file can no longer be this deep): dump() of it
  // would recurse 10^5 frames deep.
  json deep = json::array();
  for (int i = 0; i < 100000; ++i) deep = json::array({std::move(deep)});
  CHECK(json_excerpt(deep) == std::string(37, '[') + "...");
  // Same text as a full dump for everything that fits.
  const json mixed = json::parse(R"({"k": [true, null, 1.5, "s"], "z": {}})");
  CHECK(json_excerpt(mixed) == mixed.dump());
}

TEST_CASE("read_json_file names the file and what is wrong with it", "[common.json]") {
  test::TempDir dir;
  auto missing = read_json_file(dir.file("nope.json"));
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error().message == dir.file("nope.json") + ": cannot open: No such file or directory");
  CHECK(path_missing(dir.file("nope.json")));
  CHECK_FALSE(path_missing(dir.file("")));
  auto folder = read_json_file(dir.file(""));
  REQUIRE_FALSE(folder.ok());
  CHECK(test::contains(folder.error().message, "is a directory, not a JSON file"));
  auto device = read_json_file("/dev/null");
  REQUIRE_FALSE(device.ok());
  CHECK(device.error().message == "/dev/null: not a regular file, not a JSON file");
  test::write_text(dir.file("ok.json"), "{\"a\": [1, 2]}\n");
  auto ok = read_json_file(dir.file("ok.json"));
  REQUIRE(ok.ok());
  CHECK((*ok)["a"][1] == 2);
  auto small = read_json_file(dir.file("ok.json"), JsonLimits{8, 64});
  REQUIRE_FALSE(small.ok());
  CHECK(test::contains(small.error().message, "more than 8 bytes, too large for a JSON file"));
}

TEST_CASE("MetaImage headers: byte counts are whole numbers, fields appear once", "[common.volume][robust]") {
  test::TempDir dir;
  test::write_text(dir.file("d.raw"), std::string(12, '\x03'));
  const auto error = [&](const std::string& header) {
    test::write_text(dir.file("m.mhd"), header);
    auto v = load_metaimage(dir.file("m.mhd"));
    return v ? std::string() : v.error().message;
  };
  CHECK(error(probe::mha("MET_UCHAR", "3 2 2", "", "d.raw")).empty());
  CHECK(test::contains(error(probe::mha("MET_UCHAR", "3 2 2", "NDims = 3\n", "d.raw")), "NDims is given twice"));
  CHECK(test::contains(error(probe::mha("MET_UCHAR", "3.0 2 2", "", "d.raw")), "'3.0' is not a whole number"));
  CHECK(test::contains(error(probe::mha("MET_UCHAR", "3 2 2", "HeaderSize = 4611686018427387905\n", "d.raw")),
                       "is not a byte count"));
  CHECK(test::contains(error(probe::mha("MET_UCHAR", "3 2 2", "HeaderSize = -2\n", "d.raw")), "is not a byte count"));
  CHECK(test::contains(error(probe::mha("MET_UCHAR", "3 2 2", "HeaderSize = 13\n", "d.raw")),
                       "HeaderSize = 13 is past the end"));
  CHECK(test::contains(error(probe::mha("MET_UCHAR", "3 2 2", "ElementSpacing = 1 0 1\n", "d.raw")),
                       "is not a voxel spacing"));
  CHECK(test::contains(error(probe::mha("MET_UCHAR", "0 2 2", "", "d.raw")), "must be 3 integers in 1..4294967295"));
  // LOCAL data right after an ElementDataFile line that ends the file: no data.
  test::write_text(dir.file("e.mha"), "NDims = 3\nDimSize = 1 1 1\nElementType = MET_UCHAR\nElementDataFile = LOCAL");
  auto empty = load_metaimage(dir.file("e.mha"));
  REQUIRE_FALSE(empty.ok());
  CHECK(test::contains(empty.error().message, "truncated: expected 1 bytes, got 0"));
}

TEST_CASE("NRRD headers are checked before Teem allocates", "[common.volume][robust]") {
  test::TempDir dir;
  const auto load = [&](const std::string& name, const std::string& text) {
    test::write_text(dir.file(name), text);
    return load_nrrd(dir.file(name));
  };
  // Still accepted: the vector axis may have spacing nan; long but bounded headers.
  auto vec = load("v.nrrd", "NRRD0004\ndimension: 4\ntype: uchar\nsizes: 1 2 1 1\nspacings: nan 0.5 1 2\n"
                            "encoding: raw\n\nab");
  REQUIRE(vec.ok());
  CHECK(vec->spacing == glm::dvec3(0.5, 1.0, 2.0));
  std::string comments;
  for (int i = 0; i < 4000; ++i) comments += "# comment " + std::to_string(i) + "\n";
  auto commented = load("c.nrrd", probe::nrrd("type: uchar\nsizes: 1 1 2\nencoding: raw\n" + comments + "\nab"));
  REQUIRE(commented.ok());
  CHECK(commented->value_max == 'b');
  auto text = load("t.nrrd", probe::nrrd("type: ushort\nsizes: 2 1 1\nencoding: ascii\n\n7 300\n"));
  REQUIRE(text.ok());
  CHECK(text->value_max == 300.0);

  const auto error = [&](const std::string& fields) {
    auto v = load("e.nrrd", probe::nrrd(fields));
    return v ? std::string() : v.error().message;
  };
  CHECK(test::contains(error("type: uchar\nsizes: 2 2 2\nencoding: ascii\n\n1 2 3\n"), "as text, the data has only"));
  CHECK(test::contains(error("type: uchar\nsizes: 2 2 2\nencoding: hex\n\n0a0b\n"), "as hex"));
  CHECK(test::contains(error("type: uchar\nsizes: 2 2 0\nencoding: raw\n\n"), "'0' is not a whole number >= 1"));
  CHECK(test::contains(error("type: uchar\nsizes: 2 2\nencoding: raw\n\n"), "do not give 3 axis sizes"));
  CHECK(test::contains(error("type: block\nsizes: 1 1 1\nencoding: raw\n\nx"), "unsupported type 'block'"));
  CHECK(test::contains(error("type: uchar\nsizes: 1 1 1\nencoding: zip\n\nx"), "unknown encoding 'zip'"));
  CHECK(test::contains(error("type: uchar\nsizes: 1 1 1\nencoding: raw\nbyte skip: 5\n\nx"), "data holds 0"));
  CHECK(test::contains(error("type: uchar\nsizes: 1 1 1\n\nx"), "no \"encoding\" field"));
  CHECK(test::contains(error("type: uchar\nsizes: 1 1 1\nencoding: raw\nspace dimension: 3\n"
                             "space directions: (1,0,0) none (0,0,1)\n\nx"),
                       "space direction of axis 1"));
  CHECK(test::contains(error("type: uchar\nsizes: 1 1 1\nencoding: raw\ndata file: gone.raw\n"), "gone.raw"));
}

TEST_CASE("Camera files: typed fovy, known keys, one camera form", "[common.camera][robust]") {
  test::TempDir dir;
  const Box box = centred_box({1, 1, 1});
  const auto load = [&](const std::string& text) {
    test::write_text(dir.file("c.json"), text);
    return parse_camera_spec(dir.file("c.json"), box);
  };
  auto ok = load(R"({"orbit": [10, 20, 2], "fovy": 45})");
  REQUIRE(ok.ok());
  CHECK(ok->fovy_deg == 45.0);
  CHECK(load(R"({"eye": [0, -3, 0], "target": [0, 0, 0]})")->fovy_deg == 30.0);  // the default
  for (const auto& [text, expected] : std::vector<std::pair<std::string, std::string>>{
           {R"({"orbit": [0, 0], "fovy": "abc"})", "fovy must be a number"},
           {R"({"orbit": [0, 0], "fovy": null})", "fovy must be a number"},
           {R"({"orbit": [0, 0], "fovy": 200})", "fovy must be in"},
           {R"({"orbit": [0, 0], "eye": [0, 0, 1]})", "\"orbit\" excludes"},
           {R"({"eye": [0, -3, 0], "target": [0, 0, 0], "upp": [0, 0, 1]})", "unknown key \"upp\""},
           {R"([0, 0])", "camera must be a JSON object"}}) {
    INFO(text);
    auto c = load(text);
    REQUIRE_FALSE(c.ok());
    CHECK(test::contains(c.error().message, expected));
    CHECK(test::contains(c.error().message, dir.file("c.json")));
  }
}

TEST_CASE("Transfer-function names must be strings", "[common.tf][robust]") {
  const json points = json::array({json::array({0, 0, 0, 0, 0})});
  CHECK(transfer_function_from_json(json{{"name", "bone"}, {"points", points}}, "t")->name == "bone");
  CHECK(transfer_function_from_json(json{{"points", points}}, "t")->name == "t");  // the source by default
  CHECK(transfer_function_from_json(json{{"name", ""}, {"points", points}}, "t")->name.empty());
  for (const json& name : {json(7), json(nullptr), json(false), json(std::string(4097, 'n')), json::array()}) {
    INFO(name.dump().substr(0, 20));
    auto tf = transfer_function_from_json(json{{"name", name}, {"points", points}}, "t");
    REQUIRE_FALSE(tf.ok());
    CHECK(tf.error().message == "t: \"name\" must be a string of at most 4096 bytes");
  }
}

TEST_CASE("Volume spacing must be finite and within [1e-9, 1e9]", "[common.volume][robust]") {
  const std::uint8_t voxel = 1;
  CHECK(volume_from_source(&voxel, SourceType::UInt8, {1, 1, 1}, {1e-9, 1.0, 1e9}, "v").ok());
  for (const double bad : {0.0, -1.0, 1e-10, 2e9, 1e300, std::nan("")}) {
    INFO(bad);
    auto v = volume_from_source(&voxel, SourceType::UInt8, {1, 1, 1}, {1.0, bad, 1.0}, "v");
    REQUIRE_FALSE(v.ok());
    CHECK(test::contains(v.error().message, "axis 1"));
  }
}

TEST_CASE("Procedural specs keep their caps", "[common.volume][robust]") {
  CHECK(make_procedural_volume("jet:2x2x2", 1).ok());
  CHECK(make_procedural_volume("ml:2", 1).ok());
  for (const char* bad : {"ml:1025", "ml:1", "ml:-4", "ml:+4", "ml:0x10", "ml:4 ", "sphere:2", "sphere:1e3",
                          "jet:4096x4096x65", "jet:2x2", "jet:2x2x2x2", "jet:1x2x2", "jet:18446744073709551617x2x2"}) {
    INFO(bad);
    CHECK_FALSE(make_procedural_volume(bad, 1).ok());
  }
}
