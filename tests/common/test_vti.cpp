// VTK XML image data (.vti, issue 17): every layout VTK 9.1 writes, checked
// against the values VTK's own reader returns (shared/data/vti/), the array
// choice (active scalars or one the user names), byte orders, header types and
// type conversions on generated files, and bad files: each real file cut at
// many points and corrupted in its headers, each an Error naming the file.
// The hostile generated files are probes (tests/probe/bad_files.hpp), run by
// test_bad_files here and under ASan/UBSan by probe_loaders.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "../probe/bad_files.hpp"
#include "common/base64.hpp"
#include "common/volume_io.hpp"
#include "volume_test_util.hpp"

using namespace voltune;
using namespace voltune::test;

namespace {

const std::string kDir = std::string(VOLTUNE_SHARED_DATA) + "/vti/";
const std::vector<std::string> kWavelets = {"wavelet-appended-zlib.vti", "wavelet-appended-raw.vti",
                                            "wavelet-binary-base64.vti", "wavelet-ascii.vti",
                                            "wavelet-appended-zlib-uint64.vti"};
const std::array<std::uint32_t, 3> kDims{32, 24, 16};
const std::string kExtent = "\"-16 15 -12 11 -8 7\"";

std::string read_string(const std::string& path) {
  const auto bytes = read_bytes(path);
  return {bytes.begin(), bytes.end()};
}

// `text` with every `from` replaced by `to` (there must be one).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  std::size_t count = 0;
  for (auto pos = text.find(from); pos != std::string::npos; pos = text.find(from, pos + to.size())) {
    text.replace(pos, from.size(), to);
    ++count;
  }
  REQUIRE(count > 0);
  return text;
}

// File offset just past the '_' that starts the appended data.
std::size_t data_start(const std::string& text) {
  const auto tag = text.find("<AppendedData");
  REQUIRE(tag != std::string::npos);
  return text.find('_', tag) + 1;
}

std::uint32_t word_at(const std::string& text, std::size_t pos) {
  std::uint32_t v;
  std::memcpy(&v, text.data() + pos, 4);
  return v;
}
void set_word(std::string& text, std::size_t pos, std::uint32_t v) { std::memcpy(text.data() + pos, &v, 4); }

std::string be_words(std::initializer_list<std::uint64_t> words, std::size_t bytes) {
  std::string out;
  for (const std::uint64_t w : words) {
    for (std::size_t b = bytes; b-- > 0;) out.push_back(static_cast<char>((w >> (8 * b)) & 0xff));
  }
  return out;
}

// load_volume on `text` written as dir/name: the error message, which must
// name the file.
std::string error_for(const TempDir& dir, const std::string& name, const std::string& text,
                      const std::string& suffix = "") {
  write_text(dir.file(name), text);
  auto v = load_volume(dir.file(name) + suffix);
  if (v) return "(loaded)";
  CHECK(contains(v.error().message, name));
  return v.error().message;
}

}  // namespace

TEST_CASE("Every .vti layout VTK writes loads with the values VTK's reader returns", "[common.volume][vti]") {
  const auto expected = read_bytes(kDir + "wavelet-expected.raw");
  REQUIRE(expected.size() == 32u * 24u * 16u * 4u);
  std::vector<float> values(expected.size() / 4);
  std::memcpy(values.data(), expected.data(), expected.size());
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  const bool timing = std::getenv("VOLTUNE_VTI_TIMING") != nullptr;
  for (const auto& name : kWavelets) {
    INFO(name);
    const auto t0 = std::chrono::steady_clock::now();
    auto v = load_volume(kDir + name);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    INFO((v ? std::string() : v.error().message));
    REQUIRE(v.ok());
    CHECK(v->dims == kDims);
    CHECK(v->spacing == glm::dvec3(1.0, 1.25, 2.0));
    CHECK(v->type == VoxelType::Float32);
    CHECK(v->description == name);
    REQUIRE(v->voxels.size() == expected.size());
    CHECK(std::memcmp(v->voxels.data(), expected.data(), expected.size()) == 0);  // float32 bit for bit
    CHECK(v->value_min == static_cast<double>(*lo));
    CHECK(v->value_max == static_cast<double>(*hi));
    if (timing) {
      double best = ms;
      for (int i = 0; i < 20; ++i) {
        const auto t1 = std::chrono::steady_clock::now();
        auto again = load_volume(kDir + name);
        REQUIRE(again.ok());
        best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count());
      }
      std::printf("| %s | first %.2f ms | best of 20 %.2f ms |\n", name.c_str(), ms, best);
    }
  }
}

TEST_CASE(".vti: the active scalars by default, an array the user names with #NAME", "[common.volume][vti]") {
  const std::string path = kDir + "two-arrays-uint8.vti";
  const auto density = read_bytes(kDir + "two-arrays-density-expected.raw");
  REQUIRE(density.size() == 32u * 24u * 16u);

  auto active = load_volume(path);
  REQUIRE(active.ok());
  CHECK(active->type == VoxelType::UInt8);
  CHECK(active->dims == kDims);
  CHECK(active->spacing == glm::dvec3(1.0, 1.25, 2.0));
  CHECK(active->description == "two-arrays-uint8.vti");
  REQUIRE(active->voxels.size() == density.size());
  CHECK(std::memcmp(active->voxels.data(), density.data(), density.size()) == 0);

  auto named = load_volume(path + "#density");
  REQUIRE(named.ok());
  CHECK(named->voxels == active->voxels);
  CHECK(named->description == "two-arrays-uint8.vti#density");

  auto temperature = load_volume(path + "#temperature");
  INFO((temperature ? std::string() : temperature.error().message));
  REQUIRE(temperature.ok());
  CHECK(temperature->type == VoxelType::Float32);
  CHECK(temperature->dims == kDims);
  CHECK(temperature->description == "two-arrays-uint8.vti#temperature");
  CHECK(temperature->value_min == 0.0);  // the file's RangeMin and RangeMax
  CHECK(temperature->value_max == 48.0);
  auto direct = load_vti(path, VtiOptions{"temperature"});
  REQUIRE(direct.ok());
  CHECK(direct->voxels == temperature->voxels);

  auto missing = load_volume(path + "#nosuch");
  REQUIRE_FALSE(missing.ok());
  CHECK(contains(missing.error().message, "two-arrays-uint8.vti"));
  CHECK(contains(missing.error().message, "no PointData array 'nosuch' (PointData arrays: 'density', 'temperature')"));
}

TEST_CASE("Generated .vti files: big-endian, UInt64 headers, inline layouts, type conversions", "[common.volume][vti]") {
  TempDir dir;
  const auto load = [&](const std::string& text, const std::string& suffix = "") {
    write_text(dir.file("g.vti"), text);
    auto v = load_volume(dir.file("g.vti") + suffix);
    INFO((v ? std::string() : v.error().message));
    REQUIRE(v.ok());
    return std::move(v).value();
  };
  using probe::le_words;
  using probe::vti;
  using probe::vti_array;
  const std::string appended = vti_array("UInt16", "appended", "offset=\"0\"");

  SECTION("BigEndian appended raw UInt16, UInt32 header") {
    const std::string text = replaced(vti("header_type=\"UInt32\"", "0 3 0 0 0 0", appended,
                                          be_words({8}, 4) + be_words({1, 2, 0x1234, 65535}, 2)),
                                      "LittleEndian", "BigEndian");
    const Volume v = load(text);
    CHECK(v.type == VoxelType::UInt16);
    CHECK(v.dims == std::array<std::uint32_t, 3>{4, 1, 1});
    CHECK(stored<std::uint16_t>(v, 0) == 1);
    CHECK(stored<std::uint16_t>(v, 2) == 0x1234);
    CHECK(stored<std::uint16_t>(v, 3) == 65535);
  }
  SECTION("BigEndian zlib Int16, UInt64 header, two blocks") {
    const std::string a = be_words({static_cast<std::uint16_t>(-5), 7}, 2);
    const std::string b = be_words({300}, 2);
    const std::string pa = probe::zlib_bytes(a);
    const std::string pb = probe::zlib_bytes(b);
    const std::string text =
        replaced(vti("header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\"", "0 2 0 0 0 0",
                     vti_array("Int16", "appended", "offset=\"0\""),
                     be_words({2, 4, 2, pa.size(), pb.size()}, 8) + pa + pb),
                 "LittleEndian", "BigEndian");
    const Volume v = load(text);
    CHECK(v.type == VoxelType::UInt16);
    CHECK(v.source_offset == -32768.0);
    CHECK(v.value_min == -5.0);
    CHECK(v.value_max == 300.0);
    CHECK(stored<std::uint16_t>(v, 0) == 32768 - 5);
    CHECK(stored<std::uint16_t>(v, 2) == 32768 + 300);
  }
  SECTION("Inline base64, uncompressed and zlib, UInt64 headers") {
    const std::string data = le_words({10, 20, 30000}, 2);
    const std::string plain = base64_encode(le_words({6}, 8) + data);
    const std::string packed = probe::zlib_bytes(data);
    // VTK encodes a compressed array's header and its blocks as separate groups.
    const std::string zlib = base64_encode(le_words({1, 6, 6, packed.size()}, 8)) + base64_encode(packed);
    for (const auto& [attrs, text] : {std::pair{std::string("header_type=\"UInt64\""), plain},
                                      std::pair{std::string("header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\""), zlib}}) {
      const Volume v = load(vti(attrs, "0 2 0 0 0 0", vti_array("UInt16", "binary", "", "\n   " + text + "\n  ")));
      CHECK(stored<std::uint16_t>(v, 0) == 10);
      CHECK(stored<std::uint16_t>(v, 2) == 30000);
    }
  }
  SECTION("Spacing is kept, Origin read but not carried, 2-D extents give depth 1") {
    const std::string text = replaced(replaced(vti("", "5 8 -1 1 3 3", vti_array("UInt8", "ascii", "", "1 2 3 4 5 6 7 8 9 10 11 12")),
                                               "Spacing=\"1 1 1\"", "Spacing=\"0.5 2 3\""),
                                      "Origin=\"0 0 0\"", "Origin=\"10 -20 1e3\"");
    const Volume v = load(text);
    CHECK(v.dims == std::array<std::uint32_t, 3>{4, 3, 1});
    CHECK(v.spacing == glm::dvec3(0.5, 2.0, 3.0));
    CHECK(stored<std::uint8_t>(v, 11) == 12);
  }
  SECTION("Without Scalars the first array; #NAME picks another") {
    const std::string arrays = vti_array("UInt8", "ascii", "", "1 2") +
                               replaced(vti_array("Float32", "ascii", "", "0.5 -2.25"), "Name=\"a\"", "Name=\"b\"");
    const std::string text = replaced(vti("", "0 1 0 0 0 0", arrays), " Scalars=\"a\"", "");
    CHECK(load(text).type == VoxelType::UInt8);
    const Volume b = load(text, "#b");
    CHECK(b.type == VoxelType::Float32);
    CHECK(stored<float>(b, 1) == -2.25f);
  }
  SECTION("Other types are converted: Int8, Int32, UInt32, Int64, Float64") {
    const auto ascii = [&](const std::string& type, const std::string& values) {
      return load(vti("", "0 2 0 0 0 0", vti_array(type, "ascii", "", values)));
    };
    const Volume i8 = ascii("Int8", "-128 0 127");
    CHECK(i8.type == VoxelType::UInt16);
    CHECK(i8.value_min == -128.0);
    CHECK(stored<std::uint16_t>(i8, 2) == 32768 + 127);
    const Volume small = ascii("Int32", "0 17 255");
    CHECK(small.type == VoxelType::UInt8);
    CHECK(stored<std::uint8_t>(small, 1) == 17);
    CHECK(ascii("UInt32", "0 1 65535").type == VoxelType::UInt16);
    const Volume signed16 = ascii("Int64", "-1 0 300");
    CHECK(signed16.type == VoxelType::UInt16);
    CHECK(signed16.value_min == -1.0);
    const Volume wide = ascii("UInt32", "0 70000 4294967295");
    CHECK(wide.type == VoxelType::Float32);
    CHECK(stored<float>(wide, 1) == 70000.0f);
    const Volume f64 = ascii("Float64", "0.5 -2.25 1e-300");
    CHECK(f64.type == VoxelType::Float32);
    CHECK(stored<float>(f64, 1) == -2.25f);
    CHECK(stored<float>(f64, 2) == 0.0f);
  }
}

TEST_CASE("Every .vti cut short is an Error naming the file, never a crash", "[common.volume][vti][robust]") {
  TempDir dir;
  std::size_t cases = 0;
  for (const auto& name : {kWavelets[0], kWavelets[1], kWavelets[2], kWavelets[3], kWavelets[4],
                           std::string("two-arrays-uint8.vti")}) {
    const std::string text = read_string(kDir + name);
    // The last array's data (or the inline array's closing tags) ends more
    // than 40 bytes before the end of each file: every cut below breaks it.
    std::vector<std::size_t> cuts;
    for (std::size_t k = 0; k < 48; ++k) cuts.push_back(k * (text.size() - 40) / 48);
    if (const auto tag = text.find("<AppendedData"); tag != std::string::npos) {
      const std::size_t start = data_start(text);
      for (const std::size_t c : {tag, tag + 5, start - 1, start, start + 1, start + 4, start + 13, start + 30}) cuts.push_back(c);
    }
    // two-arrays: 'temperature' is the last array; 'density' survives most cuts, as it should.
    const std::string suffix = name == "two-arrays-uint8.vti" ? "#temperature" : "";
    for (const std::size_t cut : cuts) {
      INFO(name << " cut at byte " << cut << " of " << text.size());
      const std::string message = error_for(dir, "cut-" + name, text.substr(0, cut), suffix);
      CHECK(message != "(loaded)");
      ++cases;
    }
  }
  CHECK(cases >= 6 * 48);
  if (std::getenv("VOLTUNE_VTI_TIMING")) std::printf("truncated .vti cases: %zu\n", cases);
}

TEST_CASE("Corrupt .vti headers, compressors, extents, base64 and arrays give clear Errors", "[common.volume][vti][robust]") {
  TempDir dir;
  std::size_t cases = 0;
  const auto expect = [&](const std::string& name, const std::string& text, const std::string& fragment,
                          const std::string& suffix = "") {
    INFO(name << ": expecting '" << fragment << "'");
    const std::string message = error_for(dir, name, text, suffix);
    INFO(message);
    CHECK(contains(message, fragment));
    ++cases;
  };
  const std::string zlib = read_string(kDir + "wavelet-appended-zlib.vti");
  const std::string raw = read_string(kDir + "wavelet-appended-raw.vti");
  const std::string base64 = read_string(kDir + "wavelet-binary-base64.vti");
  const std::string ascii = read_string(kDir + "wavelet-ascii.vti");
  const std::string zlib64 = read_string(kDir + "wavelet-appended-zlib-uint64.vti");

  // The zlib header: blocks, block size, last block size, compressed sizes.
  const std::size_t h = data_start(zlib);
  REQUIRE(word_at(zlib, h) == 2);
  const std::uint32_t c0 = word_at(zlib, h + 12);
  const std::uint32_t c1 = word_at(zlib, h + 16);
  const auto with_word = [&](std::size_t pos, std::uint32_t v) {
    std::string t = zlib;
    set_word(t, h + pos, v);
    return t;
  };
  expect("size0-plus-1.vti", with_word(12, c0 + 1), "compressed block");
  expect("size0-zero.vti", with_word(12, 0), "compressed block 0 of 2: cannot inflate 0 bytes to 32768");
  expect("size1-huge.vti", with_word(16, 0xffffffffu), "truncated: the compressed blocks take");
  expect("blocks-huge.vti", with_word(0, 0xffffffffu), "compression header claims 4294967295 blocks");
  expect("blocks-3.vti", with_word(0, 3), "DataArray 'RTData': 20480 values, extent needs 12288");
  expect("blocks-0.vti", with_word(0, 0), "DataArray 'RTData': 0 values, extent needs 12288");
  expect("last-too-big.vti", with_word(8, 40000), "need 0 < last <= block size");
  {
    std::string swapped = with_word(12, c1);
    set_word(swapped, h + 16, c0);
    expect("sizes-swapped.vti", swapped, "compressed block 0 of 2");
  }
  {
    std::string flipped = zlib;
    for (std::size_t i = 0; i < 64; ++i) flipped[h + 20 + 1000 + i] = static_cast<char>(~flipped[h + 20 + 1000 + i]);
    expect("corrupt-zlib.vti", flipped, "corrupt zlib data");
  }
  expect("lzma.vti", replaced(zlib, "vtkZLibDataCompressor", "vtkLZMADataCompressor"),
         "compressor 'vtkLZMADataCompressor' is not supported (only vtkZLibDataCompressor)");
  expect("lz4-raw.vti", replaced(zlib64, "vtkZLibDataCompressor", "vtkLZ4DataCompressor"), "is not supported");

  // Extents: 2^40 voxels, fewer points than the data, inverted, not numbers.
  const std::string huge = "\"0 1048575 0 1048575 0 0\"";
  for (const auto& [name, text] : {std::pair{"huge-zlib.vti", zlib}, std::pair{"huge-raw.vti", raw},
                                   std::pair{"huge-base64.vti", base64}, std::pair{"huge-ascii.vti", ascii},
                                   std::pair{"huge-zlib64.vti", zlib64}}) {
    expect(name, replaced(text, kExtent, huge), "DataArray 'RTData': 12288 values, extent needs 1099511627776");
  }
  expect("small-raw.vti", replaced(raw, kExtent, "\"0 7 0 7 0 11\""), "DataArray 'RTData': 12288 values, extent needs 768");
  expect("small-ascii.vti", replaced(ascii, kExtent, "\"0 7 0 7 0 11\""), "more than 768 values, extent needs 768");
  expect("inverted.vti", replaced(zlib, kExtent, "\"15 -16 -12 11 -8 7\""), "x runs from 15 down to -16 (an inverted extent)");
  expect("extent-words.vti", replaced(raw, kExtent, "\"-16 15 -12 11 -8\""), "WholeExtent='-16 15 -12 11 -8': needs 6 numbers");
  expect("piece.vti", replaced(raw, "<Piece Extent=" + kExtent, "<Piece Extent=\"-16 15 -12 11 -8 6\""),
         "differs from WholeExtent");
  expect("values-missing.vti", replaced(ascii, "41.87828826904297 ", ""), "12287 values, extent needs 12288");

  // Base64 and byte order.
  {
    std::string bad = zlib64;
    bad[data_start(bad) + 100] = '*';
    expect("base64-char.vti", bad, "invalid base64 character");
  }
  expect("base64-inline-char.vti", replaced(base64, "AMAAAF6D", "AMAAAF6*"), "invalid base64 character");
  expect("header-uint64.vti", replaced(raw, "header_type=\"UInt32\"", "header_type=\"UInt64\""), "extent needs 12288");
  expect("big-endian.vti", replaced(raw, "LittleEndian", "BigEndian"), "3145728 values, extent needs 12288");
  expect("middle-endian.vti", replaced(raw, "LittleEndian", "MiddleEndian"), "byte_order 'MiddleEndian' is neither");
  expect("encoding.vti", replaced(raw, "encoding=\"raw\"", "encoding=\"hex\""), "AppendedData encoding='hex' is neither raw nor base64");

  // Arrays and file types.
  expect("nosuch.vti", zlib, "no PointData array 'nosuch' (PointData arrays: 'RTData')", "#nosuch");
  expect("scalars.vti", replaced(zlib, "Scalars=\"RTData\"", "Scalars=\"Density\""), "PointData Scalars='Density' names no array");
  expect("components.vti", replaced(zlib, "Name=\"RTData\"", "Name=\"RTData\" NumberOfComponents=\"3\""),
         "NumberOfComponents='3': only single-component (scalar) arrays are supported");
  expect("type.vti", replaced(raw, "type=\"Float32\"", "type=\"Bit\""), "type 'Bit' is not supported");
  expect("polydata.vti", replaced(replaced(ascii, "type=\"ImageData\"", "type=\"PolyData\""), "ImageData", "PolyData"),
         "VTKFile type 'PolyData' is not ImageData");
  expect("format.vti", replaced(ascii, "format=\"ascii\"", "format=\"hex\""), "format='hex' is not ascii, binary or appended");
  expect("no-pointdata.vti", replaced(replaced(ascii, "<PointData Scalars=\"RTData\">", "<CellData>"), "</PointData>", "</CellData>"),
         "no PointData arrays (only CellData arrays, which are not read)");
  CHECK(cases >= 35);
  if (std::getenv("VOLTUNE_VTI_TIMING")) std::printf("corrupt .vti cases: %zu\n", cases);
}
