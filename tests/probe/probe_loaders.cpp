// probe_loaders: the file loaders and JSON-file readers compiled with ASan and
// UBSan (tests/CMakeLists.txt), run on every bad file of issue 12
// (bad_files.hpp) and on good files of every format. Any sanitizer report
// aborts the child that loads the file, which fails the probe; peak memory
// and time are measured per load (docs/robustness.md, "Bad files").
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include <fcntl.h>
#include <sanitizer/lsan_interface.h>

#include "tests/probe/bad_files.hpp"

// Defaults for running the binary by hand; ctest sets the same options in
// ASAN_OPTIONS / UBSAN_OPTIONS. One allocation above 256 MiB is a report of
// its own (no probe needs more than 17 MiB), the small quarantine keeps the
// RSS figures close to what the loader itself holds.
extern "C" const char* __asan_default_options() {
  return "halt_on_error=1:abort_on_error=1:detect_leaks=1:allocator_may_return_null=0:"
         "max_allocation_size_mb=256:quarantine_size_mb=16";
}
extern "C" const char* __ubsan_default_options() { return "halt_on_error=1:print_stacktrace=1"; }

using namespace voltune;
namespace fs = std::filesystem;

namespace {

// Peak RSS growth allowed for one load, plus the size of its files. Under
// ASan every allocation carries redzones and shadow and freed memory waits in
// the quarantine; measured: at most 5.6 MiB and 39 ms for a bad file (the
// 17 MiB JSON file is refused from its size alone), 8.4 MiB for the good
// headsq volume (lavapipe CI machine, 2 cores).
constexpr long kRssSlackKiB = 32 * 1024;
constexpr double kMaxSeconds = 10.0;

struct TempRoot {
  fs::path path = fs::temp_directory_path() / ("voltune_probe_" + std::to_string(::getpid()));
  TempRoot() { fs::create_directories(path); }
  ~TempRoot() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// Run in the child after each load (outside the measurement): a loader that
// leaks on an error path would leak on every bad file a display node is sent.
void leak_check() {
  if (__lsan_do_recoverable_leak_check() != 0) ::_exit(23);
}

void run_all(const std::vector<probe::Probe>& probes, bool expect_load) {
  TempRoot root;
  const bool report = std::getenv("VOLTUNE_PROBE_REPORT") != nullptr;
  for (const auto& p : probes) {
    const probe::Outcome out = probe::run_isolated(p, root.path, leak_check);
    INFO(p.name << " -> " << out.message << " (wait status " << out.wait_status << ")");
    REQUIRE(out.completed);  // a sanitizer report, a leak or a crash ends the child early
    CHECK(out.loaded == expect_load);
    if (!expect_load) {
      CHECK(out.message.find(p.expected) != std::string::npos);
      if (!p.file.empty()) CHECK(out.message.find(p.file) != std::string::npos);
    }
    CHECK(out.rss_growth_kib <= kRssSlackKiB + static_cast<long>(out.bytes_on_disk / 1024));
    CHECK(out.seconds < kMaxSeconds);
    if (report) {
      std::printf("| %s | %.1f ms | %ld KiB | %s |\n", p.name.c_str(), out.seconds * 1e3, out.rss_growth_kib,
                  out.message.c_str());
    }
  }
}

std::vector<probe::Probe> good_files() {
  using probe::write_text;
  std::vector<probe::Probe> p;
  const auto volume = [](const std::string& f) { return probe::volume(f); };
  const std::string shared = VOLTUNE_SHARED_DATA;
  p.push_back({"shared headsq (multi-file NRRD)", "", "", nullptr,
               [shared](const std::string&) { return probe::volume(shared + "/headsq/quarter.nhdr"); }});
  p.push_back({"shared mrhead (MetaImage)", "", "", nullptr,
               [shared](const std::string&) { return probe::volume(shared + "/mrhead/HeadMRVolume.mhd"); }});
  p.push_back({"raw float32 with a sidecar", "a.raw", "",
               [](const fs::path& d) {
                 write_text(d / "a.raw", std::string(4 * 24, '\0'));
                 write_text(d / "a.raw.json", R"({"dims": [4, 3, 2], "type": "float32", "endian": "big", "source": "x"})");
               },
               volume});
  p.push_back({"gzip NRRD", "a.nrrd", "",
               [](const fs::path& d) {
                 write_text(d / "a.nrrd", probe::nrrd("type: double\nsizes: 2 2 2\nspacings: 1 2 3\nendian: little\nencoding: gzip\n\n") +
                                              probe::gzip_bytes(std::string(64, '\0')));
               },
               volume});
  p.push_back({"ascii NRRD of char", "a.nrrd", "",
               [](const fs::path& d) { write_text(d / "a.nrrd", probe::nrrd("type: signed char\nsizes: 2 1 1\nencoding: ascii\n\n-5 7\n")); },
               volume});
  p.push_back({"zlib MetaImage (LOCAL), HeaderSize -1 with CompressedDataSize", "a.mha", "",
               [](const fs::path& d) {
                 std::string packed(64, '\0');
                 uLongf size = static_cast<uLongf>(packed.size());
                 const std::string raw(12, '\x05');
                 compress(reinterpret_cast<Bytef*>(packed.data()), &size, reinterpret_cast<const Bytef*>(raw.data()),
                          static_cast<uLong>(raw.size()));
                 packed.resize(size);
                 write_text(d / "a.mha", probe::mha("MET_USHORT", "3 2 1", "CompressedData = True\nHeaderSize = -1\n"
                                                    "CompressedDataSize = " + std::to_string(size) + "\n", "LOCAL") +
                                             "junk" + packed);
               },
               volume});
  for (const char* name : {"wavelet-appended-zlib.vti", "wavelet-appended-raw.vti", "wavelet-binary-base64.vti",
                           "wavelet-ascii.vti", "wavelet-appended-zlib-uint64.vti", "two-arrays-uint8.vti",
                           "two-arrays-uint8.vti#temperature"}) {
    p.push_back({std::string("shared ") + name + " (VTK image data)", "", "", nullptr,
                 [shared, name](const std::string&) { return probe::volume(shared + "/vti/" + name); }});
  }
  p.push_back({"big-endian .vti of Float64 in zlib blocks, UInt64 header", "a.vti", "",
               [](const fs::path& d) {
                 std::string data;
                 for (const double v : {1.5, -2.0, 3.25}) {
                   unsigned char b[8];
                   std::memcpy(b, &v, 8);
                   for (int i = 7; i >= 0; --i) data.push_back(static_cast<char>(b[i]));
                 }
                 const std::string packed = probe::zlib_bytes(data);
                 std::string header;
                 for (const std::uint64_t w : {std::uint64_t{1}, std::uint64_t{24}, std::uint64_t{24}, std::uint64_t{packed.size()}}) {
                   for (int i = 7; i >= 0; --i) header.push_back(static_cast<char>((w >> (8 * i)) & 0xff));
                 }
                 std::string text = probe::vti("header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\"", "0 2 0 0 0 0",
                                               probe::vti_array("Float64", "appended", "offset=\"0\""), header + packed);
                 text.replace(text.find("LittleEndian"), 12, "BigEndian");
                 write_text(d / "a.vti", text);
               },
               volume});
  p.push_back({"procedural jet:24x12x12", "", "", nullptr, [](const std::string&) { return probe::volume("jet:24x12x12"); }});
  p.push_back({"wall config", "", "", nullptr, [](const std::string&) {
                 return probe::error_of(load_wall_config(std::string(VOLTUNE_SOURCE_DIR) + "/configs/local-2x1.json"));
               }});
  p.push_back({"session script", "", "", nullptr, [](const std::string&) {
                 return probe::error_of(load_session_script(std::string(VOLTUNE_SOURCE_DIR) + "/configs/demo-session.json"));
               }});
  p.push_back({"views file", "", "", nullptr, [](const std::string&) {
                 return probe::error_of(sweep::load_views_config(std::string(VOLTUNE_SOURCE_DIR) + "/configs/views-jet.json"));
               }});
  p.push_back({"camera file", "c.json", "",
               [](const fs::path& d) { write_text(d / "c.json", R"({"eye": [0, -3, 0], "target": [0, 0, 0], "fovy": 40})"); },
               [](const std::string& f) { return probe::error_of(parse_camera_spec(f, centred_box({1, 1, 1}))); }});
  return p;
}

// The shared .vti files (every layout VTK writes) cut short at 16 points
// each and with their zlib headers corrupted: each an Error naming the file.
std::vector<probe::Probe> vti_corruptions() {
  std::vector<probe::Probe> p;
  const std::string dir = std::string(VOLTUNE_SHARED_DATA) + "/vti/";
  const auto read = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  const auto file_of = [](std::string text) {
    return [text = std::move(text)](const fs::path& d) { probe::write_text(d / "bad.vti", text); };
  };
  for (const std::string name : {"wavelet-appended-zlib.vti", "wavelet-appended-raw.vti", "wavelet-binary-base64.vti",
                                 "wavelet-ascii.vti", "wavelet-appended-zlib-uint64.vti", "two-arrays-uint8.vti"}) {
    const std::string text = read(dir + name);
    REQUIRE(text.size() > 100);
    const std::string suffix = name == "two-arrays-uint8.vti" ? "#temperature" : "";  // the last array
    for (std::size_t k = 0; k < 16; ++k) {
      const std::size_t cut = k * (text.size() - 40) / 16;  // the data end more than 40 bytes before the end
      p.push_back({name + " cut at byte " + std::to_string(cut), "bad.vti", "", file_of(text.substr(0, cut)),
                   [suffix](const std::string& f) { return probe::volume(f + suffix); }});
    }
  }
  const std::string zlib = read(dir + "wavelet-appended-zlib.vti");
  const std::size_t h = zlib.find('_', zlib.find("<AppendedData")) + 1;  // blocks, size, last size, 2 compressed sizes
  const auto with_word = [&](std::size_t word, std::uint32_t v) {
    std::string t = zlib;
    std::memcpy(t.data() + h + 4 * word, &v, 4);
    return t;
  };
  std::uint32_t c0 = 0;
  std::memcpy(&c0, zlib.data() + h + 12, 4);
  const auto load = [](const std::string& f) { return probe::volume(f); };
  p.push_back({"vti compressed size 0 + 1", "bad.vti", "compressed block", file_of(with_word(3, c0 + 1)), load});
  p.push_back({"vti compressed size 0 - 1", "bad.vti", "compressed block 0 of 2", file_of(with_word(3, c0 - 1)), load});
  p.push_back({"vti compressed size 0 = 0", "bad.vti", "compressed block 0 of 2", file_of(with_word(3, 0)), load});
  p.push_back({"vti compressed size 1 = 2^32-1", "bad.vti", "truncated", file_of(with_word(4, 0xffffffffu)), load});
  p.push_back({"vti 2^32-1 blocks", "bad.vti", "claims 4294967295 blocks", file_of(with_word(0, 0xffffffffu)), load});
  p.push_back({"vti block size 2^32-1", "bad.vti", "extent needs 12288", file_of(with_word(1, 0xffffffffu)), load});
  std::string flipped = zlib;
  for (std::size_t i = 0; i < 64; ++i) flipped[h + 1020 + i] = static_cast<char>(~flipped[h + 1020 + i]);
  p.push_back({"vti zlib data flipped", "bad.vti", "compressed block 0 of 2", file_of(flipped), load});
  return p;
}

}  // namespace

TEST_CASE("Probe: bad volume files under ASan and UBSan", "[probe]") { run_all(probe::volume_probes(), false); }

TEST_CASE("Probe: .vti files cut short and corrupted under ASan and UBSan", "[probe]") {
  run_all(vti_corruptions(), false);
}

TEST_CASE("Probe: bad JSON files under ASan and UBSan", "[probe]") { run_all(probe::json_probes(), false); }

TEST_CASE("Probe: good files of every format under ASan and UBSan", "[probe]") { run_all(good_files(), true); }

TEST_CASE("Probe: the sanitizers are on and a report fails the probe", "[probe]") {
  TempRoot root;
  const probe::Probe overflow{"heap overflow", "", "", nullptr, [](const std::string&) -> std::optional<std::string> {
                                ::dup2(::open("/dev/null", O_WRONLY), 2);  // keep the expected report out of the log
                                std::vector<char> v(8);
                                volatile char* p = v.data();
                                p[8] = 1;  // one past the end: ASan reports and aborts
                                return "not reached";
                              }};
  const auto out = probe::run_isolated(overflow, root.path);
  CHECK_FALSE(out.completed);
}
