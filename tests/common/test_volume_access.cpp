// Issue 23: a header inside the wall's data folders cannot make a loader read
// a file outside them, by any path form, and a refusal says nothing of the
// file outside (whether it exists, how large it is).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "common/volume_access.hpp"
#include "common/volume_io.hpp"

using namespace voltune;
namespace fs = std::filesystem;

namespace {

struct Folders {
  fs::path root, data, outside;
  Folders() {
    root = fs::temp_directory_path() / ("voltune-access-" + std::to_string(getpid()));
    data = root / "data";
    outside = root / "outside";
    fs::create_directories(data / "sub");
    fs::create_directories(outside);
    write(outside / "secret.raw", std::string(1221, 's'));
    write(data / "voxels.raw", std::string(3, '\x7f'));
  }
  ~Folders() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
  static void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
  std::string mhd(const std::string& name, const std::string& data_file) const {
    write(data / name, "ObjectType = Image\nNDims = 3\nDimSize = 3 1 1\nElementType = MET_UCHAR\nElementDataFile = " +
                           data_file + "\n");
    return (data / name).string();
  }
  std::string nrrd(const std::string& name, const std::string& data_file) const {
    write(data / name, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 3 1 1\nencoding: raw\ndata file: " + data_file + "\n");
    return (data / name).string();
  }
};

// The error with every mention of `named` taken out: what it tells beyond the name.
std::string beyond_name(const std::string& message, const std::string& named) {
  std::string m = message;
  for (std::size_t at; (at = m.find(named)) != std::string::npos;) m.replace(at, named.size(), "<file>");
  return m;
}

}  // namespace

TEST_CASE("Detached data files outside the data folders are refused by every path form", "[common.access]") {
  Folders f;
  const VolumeFileScope scope({f.data.string()});
  const std::string secret = (f.outside / "secret.raw").string();
  fs::create_symlink(secret, f.data / "link.raw");
  struct Case {
    const char* what;
    std::string header;
    std::string named;  // as the error names the data file
  };
  const std::vector<Case> cases = {
      {"MetaImage, absolute", f.mhd("abs.mhd", secret), secret},
      {"MetaImage, ../", f.mhd("rel.mhd", "../outside/secret.raw"), "../outside/secret.raw"},
      {"MetaImage, a link inside to outside", f.mhd("link.mhd", "link.raw"), "link.raw"},
      {"MetaImage, /etc/hostname", f.mhd("etc.mhd", "/etc/hostname"), "/etc/hostname"},
      {"NRRD, absolute", f.nrrd("abs.nhdr", secret), secret},
      {"NRRD, ../", f.nrrd("rel.nhdr", "../outside/secret.raw"), "../outside/secret.raw"},
      {"NRRD, /etc/passwd", f.nrrd("etc.nhdr", "/etc/passwd"), "/etc/passwd"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    auto v = load_volume(c.header);
    REQUIRE_FALSE(v.ok());
    const std::string& m = v.error().message;
    CHECK_THAT(m, Catch::Contains("no readable file of that name inside the wall's data folders"));
    CHECK(m.find("1221") == std::string::npos);  // the secret's size
    CHECK(m.find("No such file") == std::string::npos);
  }
  // Existing or not, the words are the same.
  auto there = load_volume(f.mhd("probe.mhd", secret));
  auto missing = load_volume(f.mhd("probe.mhd", (f.outside / "nothing.raw").string()));
  REQUIRE_FALSE(there.ok());
  REQUIRE_FALSE(missing.ok());
  const auto tail = [](const std::string& m) { return m.substr(m.rfind("': ") + 3); };
  CHECK(tail(there.error().message) == tail(missing.error().message));
  CHECK(beyond_name(there.error().message, secret) ==
        beyond_name(missing.error().message, (f.outside / "nothing.raw").string()));

  // A raw file whose sidecar is a link to a file outside.
  Folders::write(f.outside / "layout.json", R"({"dims": [3, 1, 1], "type": "uint8"})");
  fs::create_symlink(f.outside / "layout.json", f.data / "voxels.raw.json");
  auto raw = load_volume((f.data / "voxels.raw").string());
  REQUIRE_FALSE(raw.ok());
  CHECK_THAT(raw.error().message, Catch::Contains("no readable file of that name inside the wall's data folders"));
}

TEST_CASE("Inside the data folders detached files load, and with no scope any file does", "[common.access]") {
  Folders f;
  {
    const VolumeFileScope scope({f.data.string()});
    Folders::write(f.data / "sub" / "inside.raw", std::string(3, '\x40'));
    auto v = load_volume(f.mhd("good.mhd", "sub/inside.raw"));
    INFO((v ? "" : v.error().message));
    REQUIRE(v.ok());
    CHECK(v->dims[0] == 3);
    auto n = load_volume(f.nrrd("good.nhdr", "sub/inside.raw"));
    INFO((n ? "" : n.error().message));
    CHECK(n.ok());
    // A scope of no folders (a wall without data_dirs) allows no file at all.
    const VolumeFileScope none({});
    CHECK_FALSE(load_volume(f.mhd("good2.mhd", "sub/inside.raw")).ok());
  }
  // Outside any scope (the command-line tools on the user's own files).
  auto v = load_volume(f.mhd("free.mhd", (f.outside / "secret.raw").string()));
  // 1221 bytes for 3 voxels: refused for its size, which may be said here.
  REQUIRE_FALSE(v.ok());
  CHECK(v.error().message.find("inside the wall's data folders") == std::string::npos);
  CHECK(check_volume_file((f.outside / "secret.raw").string()).ok());
}

TEST_CASE("A volume larger than the wall's limit is refused before it is allocated", "[common.access]") {
  Folders f;
  Folders::write(f.data / "cube.raw", std::string(16 * 16 * 16, '\x10'));
  Folders::write(f.data / "cube.raw.json", R"({"dims": [16, 16, 16], "type": "uint8"})");
  const std::string cube = (f.data / "cube.raw").string();
  {
    const VolumeFileScope scope({f.data.string()}, 4095);
    auto v = load_volume(cube);
    REQUIRE_FALSE(v.ok());
    CHECK_THAT(v.error().message, Catch::Contains("cube.raw") && Catch::Contains("limits.max_volume_mb"));
    // The headers that only name sizes: refused the same way, before any data is read.
    Folders::write(f.data / "big.mhd", "ObjectType = Image\nNDims = 3\nDimSize = 16 16 16\nElementType = MET_UCHAR\nElementDataFile = cube.raw\n");
    auto m = load_volume((f.data / "big.mhd").string());
    REQUIRE_FALSE(m.ok());
    CHECK_THAT(m.error().message, Catch::Contains("limits.max_volume_mb"));
  }
  const VolumeFileScope scope({f.data.string()}, 4096);
  CHECK(load_volume(cube).ok());
}
