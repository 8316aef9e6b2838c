#pragma once
// The bad-file probes of issue 12 (docs/robustness.md, "Bad files"). Each
// probe writes one hostile input into a fresh folder and calls the loader a
// user's input reaches (load_volume, load_transfer_function, ...), which must
// return an Error with a given fragment, naming the file. run_isolated() runs
// the load in a forked child, so an abort, a crash or a sanitizer report is a
// failed probe instead of the end of the test program, and the child's peak
// RSS growth and time are the load's alone.
//
// Used by test_common (normal build, tests/common/test_bad_files.cpp) and by
// probe_loaders (the loaders built with ASan + UBSan, tests/probe/). The
// head's readers (session scripts, sweep views) are only in probe_loaders,
// which compiles their sources: define VOLTUNE_PROBE_HEAD for them.
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <zlib.h>

#include "common/camera.hpp"
#include "common/result.hpp"
#include "common/strict_json.hpp"
#include "common/transfer_function.hpp"
#include "common/volume_io.hpp"
#include "common/wall_config.hpp"
#ifdef VOLTUNE_PROBE_HEAD
#include "head/wall/session_script.hpp"
#include "head/study/sweep_views.hpp"
#endif

namespace voltune::probe {

namespace fs = std::filesystem;

struct Probe {
  std::string name;
  std::string file;      // the input, relative to the probe's folder; the message must name it
  std::string expected;  // a fragment of the error message
  std::function<void(const fs::path& dir)> setup;  // writes the files (not measured)
  // Loads dir / file; the error message, or nullopt when the input was accepted.
  std::function<std::optional<std::string>(const std::string& path)> load;
};

struct Outcome {
  bool completed = false;  // the child reported back and exited with status 0
  int wait_status = 0;
  bool loaded = false;     // the loader accepted the input (a failed probe)
  std::string message;
  double seconds = 0.0;
  long rss_growth_kib = 0;          // the child's peak RSS during the load minus before it
  std::uint64_t bytes_on_disk = 0;  // all files of the probe
};

inline void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
}

inline std::string gzip_bytes(const std::string& data) {
  z_stream z{};
  deflateInit2(&z, 9, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);  // +16: gzip wrapper
  std::string out(deflateBound(&z, static_cast<uLong>(data.size())) + 32, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

inline std::optional<std::string> error_of(const Status& s) {
  if (s) return std::nullopt;
  return s.error().message;
}
template <class T>
std::optional<std::string> error_of(const Result<T>& r) {
  if (r) return std::nullopt;
  return r.error().message;
}

inline std::optional<std::string> volume(const std::string& path, const RawOptions& raw = {}) {
  return error_of(load_volume(path, raw));
}

inline RawOptions raw_layout(std::array<std::uint32_t, 3> dims, SourceType type) {
  RawOptions o;
  o.dims = dims;
  o.type = type;
  return o;
}

inline std::string mha(const std::string& type, const std::string& dims, const std::string& extra,
                       const std::string& data_file) {
  return "ObjectType = Image\nNDims = 3\nDimSize = " + dims + "\nElementType = " + type + "\n" + extra +
         "ElementDataFile = " + data_file + "\n";
}

inline std::string nrrd(const std::string& fields) { return "NRRD0004\ndimension: 3\n" + fields; }

// A .vti file as vtkXMLImageDataWriter lays it out: `file_attrs` on
// <VTKFile> (header_type, compressor, ...), one Piece of `extent`, the
// DataArray elements `arrays` in PointData (Scalars="a"), and `appended`
// (raw bytes after the '_') when not empty.
inline std::string vti(const std::string& file_attrs, const std::string& extent, const std::string& arrays,
                       const std::string& appended = "") {
  return "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" " +
         file_attrs + ">\n <ImageData WholeExtent=\"" + extent + "\" Origin=\"0 0 0\" Spacing=\"1 1 1\">\n  <Piece Extent=\"" +
         extent + "\">\n   <PointData Scalars=\"a\">\n" + arrays + "   </PointData>\n  </Piece>\n </ImageData>\n" +
         (appended.empty() ? "" : " <AppendedData encoding=\"raw\">\n  _" + appended + "\n </AppendedData>\n") + "</VTKFile>\n";
}

inline std::string vti_array(const std::string& type, const std::string& format, const std::string& extra = "",
                             const std::string& text = "") {
  return "    <DataArray type=\"" + type + "\" Name=\"a\" format=\"" + format + "\" " + extra + ">" + text +
         "</DataArray>\n";
}

// Little-endian header words (UInt32, or UInt64 with bytes = 8).
inline std::string le_words(std::initializer_list<std::uint64_t> words, std::size_t bytes = 4) {
  std::string out;
  for (const std::uint64_t w : words) {
    for (std::size_t b = 0; b < bytes; ++b) out.push_back(static_cast<char>((w >> (8 * b)) & 0xff));
  }
  return out;
}

inline std::string zlib_bytes(const std::string& data) {
  uLongf size = compressBound(static_cast<uLong>(data.size()));
  std::string out(size, '\0');
  compress2(reinterpret_cast<Bytef*>(out.data()), &size, reinterpret_cast<const Bytef*>(data.data()),
            static_cast<uLong>(data.size()), 9);
  out.resize(size);
  return out;
}

inline const std::string& deep_brackets() {
  static const std::string text(100000, '[');  // issue 12: SIGSEGV in the error excerpt
  return text;
}

inline std::vector<Probe> volume_probes() {
  std::vector<Probe> p;
  const auto one_byte = [](const std::string& name) {
    return [name](const fs::path& dir) { write_text(dir / name, "x"); };
  };
  // Raw files.
  p.push_back({"raw 2097152x2097152x524288 float32 (2^63 bytes)", "a.raw", "truncated: expected 9223372036854775808",
               one_byte("a.raw"),
               [](const std::string& f) { return volume(f, raw_layout({2097152, 2097152, 524288}, SourceType::Float32)); }});
  p.push_back({"raw 1-byte file, --raw-dims 1000x1000x2000", "a.raw", "truncated: expected 2000000000 bytes, got 1",
               one_byte("a.raw"),
               [](const std::string& f) { return volume(f, raw_layout({1000, 1000, 2000}, SourceType::UInt8)); }});
  p.push_back({"raw dims 4294967295^3", "a.raw", "overflow the voxel count", one_byte("a.raw"),
               [](const std::string& f) {
                 return volume(f, raw_layout({4294967295u, 4294967295u, 4294967295u}, SourceType::Float32));
               }});
  p.push_back({"raw sidecar with an unknown key", "a.raw", "unknown key \"spacings\"",
               [](const fs::path& dir) {
                 write_text(dir / "a.raw", "x");
                 write_text(dir / "a.raw.json", R"({"dims": [1, 1, 1], "type": "uint8", "spacings": [1, 1, 2]})");
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"raw sidecar with a duplicate key", "a.raw.json", "line 3: duplicate key 'dims'",
               [](const fs::path& dir) {
                 write_text(dir / "a.raw", "x");
                 write_text(dir / "a.raw.json", "{\"dims\": [1, 1, 1],\n \"type\": \"uint8\",\n \"dims\": [9, 9, 9]}");
               },
               [](const std::string& f) { return volume(f.substr(0, f.size() - 5)); }});
  p.push_back({"raw sidecar that is a directory", "a.raw.json", "is a directory, not a JSON file",
               [](const fs::path& dir) {
                 write_text(dir / "a.raw", "x");
                 fs::create_directory(dir / "a.raw.json");
               },
               [](const std::string& f) { return volume(f.substr(0, f.size() - 5)); }});
  p.push_back({"raw sidecar nested 100000 deep", "a.raw.json", "nested deeper than",
               [](const fs::path& dir) {
                 write_text(dir / "a.raw", "x");
                 write_text(dir / "a.raw.json", deep_brackets());
               },
               [](const std::string& f) { return volume(f.substr(0, f.size() - 5)); }});
  p.push_back({"a directory as the volume", "vol", "is a directory", [](const fs::path& dir) { fs::create_directory(dir / "vol"); },
               [](const std::string& f) { return volume(f, raw_layout({1, 1, 1}, SourceType::UInt8)); }});
  p.push_back({"raw spacing 1e300", "a.raw", "voxel spacing",
               [](const fs::path& dir) {
                 write_text(dir / "a.raw", "x");
                 write_text(dir / "a.raw.json", R"({"dims": [1, 1, 1], "type": "uint8", "spacing": [1e300, 1, 1]})");
               },
               [](const std::string& f) { return volume(f); }});

  // MetaImage.
  p.push_back({"mha DimSize 2147483647 715827883 3 float, HeaderSize past the end", "a.mha",
               "HeaderSize = 100 is past the end",
               [](const fs::path& dir) { write_text(dir / "a.mha", mha("MET_FLOAT", "2147483647 715827883 3", "HeaderSize = 100\n", "LOCAL") + "xx"); },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"mha DimSize 2147483647 715827883 3 float, HeaderSize 0", "a.mha",
               "truncated: expected 18446744073709551612 bytes, got 2",
               [](const fs::path& dir) { write_text(dir / "a.mha", mha("MET_FLOAT", "2147483647 715827883 3", "HeaderSize = 0\n", "LOCAL") + "xx"); },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"mha HeaderSize = -1 with a huge DimSize", "a.mha", "truncated: expected 18446744073709551612 bytes",
               [](const fs::path& dir) { write_text(dir / "a.mha", mha("MET_FLOAT", "2147483647 715827883 3", "HeaderSize = -1\n", "LOCAL") + "xx"); },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"mhd CompressedDataSize 2000000000, 10 bytes of data", "a.mhd",
               "CompressedDataSize = 2000000000, got 10 bytes",
               [](const fs::path& dir) {
                 write_text(dir / "a.mhd", mha("MET_UCHAR", "1000 1000 2000", "CompressedData = True\nCompressedDataSize = 2000000000\n", "a.zraw"));
                 write_text(dir / "a.zraw", "0123456789");
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"mhd 1000x1000x2000 from 10 compressed bytes", "a.mhd", "compressed bytes cannot hold",
               [](const fs::path& dir) {
                 write_text(dir / "a.mhd", mha("MET_UCHAR", "1000 1000 2000", "CompressedData = True\n", "a.zraw"));
                 write_text(dir / "a.zraw", "0123456789");
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"mhd DimSize 1e300", "a.mhd", "'1e300' is not a whole number",
               [](const fs::path& dir) {
                 write_text(dir / "a.mhd", mha("MET_UCHAR", "1e300 1 1", "", "a.raw"));
                 write_text(dir / "a.raw", "x");
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"mhd HeaderSize 1e300", "a.mhd", "'1e300' is not a whole number",
               [](const fs::path& dir) {
                 write_text(dir / "a.mhd", mha("MET_UCHAR", "1 1 1", "HeaderSize = 1e300\n", "a.raw"));
                 write_text(dir / "a.raw", "x");
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"mhd ElementSpacing 1e300", "a.mhd", "voxel spacing",
               [](const fs::path& dir) {
                 write_text(dir / "a.mhd", mha("MET_UCHAR", "1 1 1", "ElementSpacing = 1e300 1 1\n", "a.raw"));
                 write_text(dir / "a.raw", "x");
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"mhd ElementSpacing -1 nan 1", "a.mhd", "bad number in ElementSpacing = -1 nan 1",
               [](const fs::path& dir) {
                 write_text(dir / "a.mhd", mha("MET_UCHAR", "1 1 1", "ElementSpacing = -1 nan 1\n", "a.raw"));
                 write_text(dir / "a.raw", "x");
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"mha of 2 MiB without a line end", "a.mha", "no ElementDataFile field in the first 1048576 bytes",
               [](const fs::path& dir) { write_text(dir / "a.mha", "NDims = 3" + std::string(2 << 20, ' ')); },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"mhd whose data file is a directory", "a.mhd", "is a directory",
               [](const fs::path& dir) {
                 write_text(dir / "a.mhd", mha("MET_UCHAR", "1 1 1", "", "d"));
                 fs::create_directory(dir / "d");
               },
               [](const std::string& f) { return volume(f); }});

  // NRRD.
  p.push_back({"nrrd sizes 100000^3 ushort, 10 bytes of data", "a.nrrd", "need 2000000000000000 bytes, the data holds 10",
               [](const fs::path& dir) {
                 write_text(dir / "a.nrrd", nrrd("type: ushort\nsizes: 100000 100000 100000\nencoding: raw\n\n0123456789"));
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"nrrd sizes 1000x1000x2000 gzip from 30 bytes", "a.nrrd", "more than 1032 times",
               [](const fs::path& dir) {
                 write_text(dir / "a.nrrd", nrrd("type: uchar\nsizes: 1000 1000 2000\nencoding: gzip\n\n") + gzip_bytes("abc"));
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"nrrd sizes overflowing 2^64", "a.nrrd", "overflow the byte count",
               [](const fs::path& dir) {
                 write_text(dir / "a.nrrd", nrrd("type: double\nsizes: 4294967295 4294967295 4294967295\nencoding: raw\n\nx"));
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"nrrd header of 80000 key/value lines", "a.nrrd", "header has more than 4096 lines",
               [](const fs::path& dir) {
                 std::string text = nrrd("type: uchar\nsizes: 1 1 1\nencoding: raw\n");
                 for (int i = 0; i < 80000; ++i) text += "key" + std::to_string(i) + ":=value\n";
                 write_text(dir / "a.nrrd", text + "\nx");
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"nrrd spacings -1 nan 1", "a.nrrd", "spacing '-1' is not a finite number > 0",
               [](const fs::path& dir) {
                 write_text(dir / "a.nrrd", nrrd("type: uchar\nsizes: 1 1 1\nspacings: -1 nan 1\nencoding: raw\n\nx"));
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"nrrd spacings 1 nan 1", "a.nrrd", "spacing 'nan' is not a finite number > 0",
               [](const fs::path& dir) {
                 write_text(dir / "a.nrrd", nrrd("type: uchar\nsizes: 1 1 1\nspacings: 1 nan 1\nencoding: raw\n\nx"));
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"nhdr whose data file is a directory", "a.nhdr", "is a directory",
               [](const fs::path& dir) {
                 write_text(dir / "a.nhdr", nrrd("type: uchar\nsizes: 1 1 1\nencoding: raw\ndata file: d\n"));
                 fs::create_directory(dir / "d");
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"nhdr data file pattern with %s%n", "a.nhdr", "must hold one %d-style conversion",
               [](const fs::path& dir) {
                 write_text(dir / "a.nhdr", nrrd("type: uchar\nsizes: 1 1 2\nencoding: raw\ndata file: x%s%n 1 2 1\n"));
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"nhdr data file pattern naming 2^31 files", "a.nhdr", "names more than 65536 files",
               [](const fs::path& dir) {
                 write_text(dir / "a.nhdr", nrrd("type: uchar\nsizes: 1 1 2\nencoding: raw\ndata file: x%d 0 2147483647 1\n"));
               },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"nrrd of 2 MiB without a blank line", "a.nrrd", "header longer than 1048576 bytes",
               [](const fs::path& dir) { write_text(dir / "a.nrrd", "NRRD0004\n# " + std::string(2 << 20, 'x')); },
               [](const std::string& f) { return volume(f); }});
  p.push_back({"not a NRRD at all", "a.nrrd", "not a NRRD file",
               [](const fs::path& dir) { write_text(dir / "a.nrrd", "1 2 3 4\n5 6 7 8\n"); },
               [](const std::string& f) { return volume(f); }});

  // VTK XML image data (.vti).
  const auto load = [](const std::string& f) { return volume(f); };
  const auto vti_file = [](std::string text) {
    return [text = std::move(text)](const fs::path& dir) { write_text(dir / "a.vti", text); };
  };
  const auto appended_u8 = [](const std::string& extent, const std::string& data) {
    return vti("header_type=\"UInt32\"", extent, vti_array("UInt8", "appended", "offset=\"0\""), data);
  };
  const auto zlib_u8 = [](const std::string& extent, const std::string& data) {
    return vti("header_type=\"UInt32\" compressor=\"vtkZLibDataCompressor\"", extent,
               vti_array("UInt8", "appended", "offset=\"0\""), data);
  };
  const std::string abc = le_words({3}) + "abc";
  p.push_back({"vti extent of 2^40 voxels, 3 bytes of data", "a.vti", "DataArray 'a': 3 values, extent needs 1099511627776",
               vti_file(appended_u8("0 1048575 0 1048575 0 0", abc)), load});
  p.push_back({"vti extent of 2^40 voxels, ascii", "a.vti", "3 values, extent needs 1099511627776",
               vti_file(vti("", "0 1048575 0 1048575 0 0", vti_array("UInt8", "ascii", "", "1 2 3"))), load});
  p.push_back({"vti extent 4294967296 points along x", "a.vti", "4294967296 points along x",
               vti_file(appended_u8("0 4294967295 0 0 0 0", abc)), load});
  p.push_back({"vti extent of 2^63 points (int64 limits)", "a.vti", "points along x",
               vti_file(appended_u8("-9223372036854775808 9223372036854775807 0 0 0 0", abc)), load});
  p.push_back({"vti extent 2^21 x 2^21 x 2^21 Float64 (overflow)", "a.vti", "overflow",
               vti_file(vti("", "0 2097151 0 2097151 0 2097151", vti_array("Float64", "ascii", "", "1"))), load});
  p.push_back({"vti inverted extent", "a.vti", "an inverted extent", vti_file(appended_u8("0 2 5 0 0 0", abc)), load});
  p.push_back({"vti extent 1e300", "a.vti", "'1e300' is not a whole number", vti_file(appended_u8("0 1e300 0 0 0 0", abc)), load});
  p.push_back({"vti uncompressed size 2^32-1, 3 bytes", "a.vti", "4294967295 values, extent needs 3",
               vti_file(appended_u8("0 2 0 0 0 0", le_words({0xffffffffu}) + "abc")), load});
  p.push_back({"vti UInt64 uncompressed size 2^64-1", "a.vti", "18446744073709551615 values, extent needs 3",
               vti_file(vti("header_type=\"UInt64\"", "0 2 0 0 0 0", vti_array("UInt8", "appended", "offset=\"0\""),
                            le_words({~std::uint64_t{0}}, 8) + "abc")), load});
  p.push_back({"vti appended data cut short", "a.vti", "truncated",
               vti_file(appended_u8("0 99 0 0 0 0", le_words({100}) + "abc")), load});
  p.push_back({"vti zlib header claiming 2^32-1 blocks", "a.vti", "claims 4294967295 blocks",
               vti_file(zlib_u8("0 2 0 0 0 0", le_words({0xffffffffu, 32768, 3, 11}))), load});
  p.push_back({"vti zlib block size 0", "a.vti", "block size 0",
               vti_file(zlib_u8("0 2 0 0 0 0", le_words({1, 0, 3, 11}) + zlib_bytes("abc"))), load});
  p.push_back({"vti zlib compressed size 2^32-1", "a.vti", "truncated: the compressed blocks take 4294967295 bytes",
               vti_file(zlib_u8("0 2 0 0 0 0", le_words({1, 32768, 3, 0xffffffffu}) + zlib_bytes("abc"))), load});
  p.push_back({"vti zlib 1000x1000x100 from 11 bytes", "a.vti", "bytes cannot hold",
               vti_file(zlib_u8("0 999 0 999 0 99", le_words({1, 100000000, 0, 11}) + zlib_bytes("abc"))), load});
  p.push_back({"vti corrupt zlib block", "a.vti", "corrupt zlib data",
               vti_file(zlib_u8("0 2 0 0 0 0", le_words({1, 32768, 3, 11}) + "0123456789x")), load});
  p.push_back({"vti zlib block inflating to fewer bytes", "a.vti", "cannot inflate",
               vti_file(zlib_u8("0 3 0 0 0 0", [] {
                 const std::string packed = zlib_bytes("abc");
                 return le_words({1, 32768, 4, packed.size()}) + packed;
               }())), load});
  p.push_back({"vti unknown compressor", "a.vti", "compressor 'vtkLZ4DataCompressor' is not supported",
               vti_file(vti("compressor=\"vtkLZ4DataCompressor\"", "0 2 0 0 0 0", vti_array("UInt8", "appended", "offset=\"0\""), abc)),
               load});
  p.push_back({"vti bad base64", "a.vti", "invalid base64 character",
               vti_file(vti("", "0 2 0 0 0 0", vti_array("UInt8", "binary", "", "AwAAAG!iYw=="))), load});
  p.push_back({"vti base64 cut short", "a.vti", "truncated: 3 bytes of data, at most 2 there",
               vti_file(vti("", "0 2 0 0 0 0", vti_array("UInt8", "binary", "", "AwAAAGFi"))), load});
  p.push_back({"vti offset past the end", "a.vti", "offset 1000 is past the end",
               vti_file(vti("", "0 2 0 0 0 0", vti_array("UInt8", "appended", "offset=\"1000\""), abc)), load});
  p.push_back({"vti AppendedData without '_'", "a.vti", "does not start with '_'",
               vti_file("<VTKFile type=\"ImageData\"><AppendedData encoding=\"raw\">\n  abc</AppendedData></VTKFile>"), load});
  p.push_back({"vti header_type UInt16", "a.vti", "header_type 'UInt16' is neither UInt32 nor UInt64",
               vti_file(vti("header_type=\"UInt16\"", "0 2 0 0 0 0", vti_array("UInt8", "appended", "offset=\"0\""), abc)),
               load});
  p.push_back({"vti PolyData", "a.vti", "VTKFile type 'PolyData' is not ImageData",
               vti_file("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\"><PolyData/></VTKFile>\n"), load});
  p.push_back({"vti that is not XML", "a.vti", "not valid XML", vti_file(std::string("\x89PNG\r\n\x1a\n\0\0\0", 11)), load});
  p.push_back({"vti of 100000 nested elements", "a.vti", "not valid XML", vti_file([] {
                 std::string text = "<VTKFile type=\"ImageData\">";
                 for (int i = 0; i < 100000; ++i) text += "<a>";
                 return text;
               }()), load});
  p.push_back({"vti without the array named", "a.vti", "no PointData array 'nosuch' (PointData arrays: 'a')",
               vti_file(vti("", "0 2 0 0 0 0", vti_array("UInt8", "ascii", "", "1 2 3"))),
               [](const std::string& f) { return volume(f + "#nosuch"); }});
  p.push_back({"vti Scalars naming no array", "a.vti", "Scalars='a' names no array",
               vti_file(vti("", "0 2 0 0 0 0", "")), load});
  p.push_back({"vti with 3 components", "a.vti", "only single-component",
               vti_file(vti("", "0 0 0 0 0 0", vti_array("Float32", "ascii", "NumberOfComponents=\"3\"", "1 2 3"))), load});
  p.push_back({"vti of type String", "a.vti", "type 'String' is not supported",
               vti_file(vti("", "0 0 0 0 0 0", vti_array("String", "ascii", "", "1"))), load});
  p.push_back({"vti ascii Float32 1e300", "a.vti", "'1e300' is outside the Float32 range",
               vti_file(vti("", "0 1 0 0 0 0", vti_array("Float32", "ascii", "", "1 1e300"))), load});
  p.push_back({"vti Float64 1e300", "a.vti", "Float64 value 1e+300 (voxel 1) is outside the float32 range",
               vti_file(vti("", "0 1 0 0 0 0", vti_array("Float64", "ascii", "", "1 1e300"))), load});
  p.push_back({"vti ascii UInt8 300", "a.vti", "value 1 '300' is not a UInt8",
               vti_file(vti("", "0 1 0 0 0 0", vti_array("UInt8", "ascii", "", "1 300"))), load});
  p.push_back({"vti ascii Float32 nan", "a.vti", "NaN or Inf",
               vti_file(vti("", "0 1 0 0 0 0", vti_array("Float32", "ascii", "", "1 nan"))), load});
  p.push_back({"vti that is a directory", "a.vti", "is a directory", [](const fs::path& dir) { fs::create_directory(dir / "a.vti"); },
               load});

  // Procedural specs (no file: the spec is the input).
  p.push_back({"ml:1025", "", "size must be a whole number in 2..1024", nullptr,
               [](const std::string&) { return volume("ml:1025"); }});
  p.push_back({"sphere:99999999999999999999", "", "size must be a whole number in 3..1024", nullptr,
               [](const std::string&) { return volume("sphere:99999999999999999999"); }});
  p.push_back({"jet:4096x4096x4096", "", "more than 2^30 voxels", nullptr,
               [](const std::string&) { return volume("jet:4096x4096x4096"); }});
  p.push_back({"jet:4097x2x2", "", "each a whole number in 2..4096", nullptr,
               [](const std::string&) { return volume("jet:4097x2x2"); }});
  return p;
}

inline std::vector<Probe> json_probes() {
  std::vector<Probe> p;
  const auto text_file = [](const std::string& name, std::string text) {
    return [name, text = std::move(text)](const fs::path& dir) { write_text(dir / name, text); };
  };
  const auto folder = [](const std::string& name) {
    return [name](const fs::path& dir) { fs::create_directory(dir / name); };
  };
  const auto tf = [](const std::string& f) { return error_of(load_transfer_function(f)); };
  const auto wall = [](const std::string& f) { return error_of(load_wall_config(f)); };
  const auto camera = [](const std::string& f) { return error_of(parse_camera_spec(f, centred_box({1, 1, 1}))); };

  p.push_back({"tf name is a number", "tf.json", "\"name\" must be a string of at most 4096 bytes",
               text_file("tf.json", R"({"name": 7, "points": [[0, 0, 0, 0, 0]]})"), tf});
  p.push_back({"tf name is null", "tf.json", "\"name\" must be a string of at most 4096 bytes",
               text_file("tf.json", R"({"name": null, "points": [[0, 0, 0, 0, 0]]})"), tf});
  p.push_back({"tf is a directory (--tf some-folder)", "some-folder", "is a directory, not a JSON file", folder("some-folder"), tf});
  p.push_back({"tf with a duplicate key", "tf.json", "line 3: duplicate key 'points'",
               text_file("tf.json", "{\"points\": [[0, 0, 0, 0, 0]],\n \"name\": \"x\",\n \"points\": [[1, 1, 1, 1, 1]]}"), tf});
  p.push_back({"tf nested 100000 deep", "tf.json", "line 1: nested deeper than 64 levels", text_file("tf.json", deep_brackets()), tf});
  p.push_back({"tf of 17 MiB", "tf.json", "too large for a JSON file",
               text_file("tf.json", "{\"name\": \"" + std::string(17 << 20, 'x') + "\"}"), tf});
  p.push_back({"wall is a directory (--wall some-folder)", "some-folder", "is a directory, not a JSON file", folder("some-folder"), wall});
  p.push_back({"wall of 100000 nested [", "wall.json", "nested deeper than 64 levels", text_file("wall.json", deep_brackets()), wall});
  p.push_back({"wall of 100000 nested [] (valid JSON)", "wall.json", "nested deeper than 64 levels",
               text_file("wall.json", deep_brackets() + std::string(100000, ']')), wall});
  p.push_back({"wall with a duplicate key", "wall.json", "line 3: duplicate key 'nodes'",
               text_file("wall.json", "{\"name\": \"w\",\n \"nodes\": [],\n \"nodes\": []}"), wall});
  p.push_back({"wall with a duplicate key in a node", "wall.json", "line 2: duplicate key 'id'",
               text_file("wall.json", "{\"name\": \"w\", \"nodes\": [\n {\"id\": \"a\", \"id\": \"b\"}]}"), wall});
  p.push_back({"wall with a duplicate escaped key", "wall.json", "duplicate key 'name'",
               text_file("wall.json", "{\"name\": \"w\", \"n\\u0061me\": \"v\"}"), wall});
  p.push_back({"wall that is not JSON", "wall.json", "not valid JSON: line 2, column 1",
               text_file("wall.json", "{\"name\":\n}"), wall});
  p.push_back({"camera fovy \"abc\"", "cam.json", "fovy must be a number",
               text_file("cam.json", R"({"orbit": [0, 0], "fovy": "abc"})"), camera});
  p.push_back({"camera with an unknown key", "cam.json", "unknown key \"fov\"",
               text_file("cam.json", R"({"orbit": [0, 0], "fov": 40})"), camera});
  p.push_back({"camera with a duplicate key", "cam.json", "duplicate key 'orbit'",
               text_file("cam.json", R"({"orbit": [0, 0], "orbit": [1, 1]})"), camera});
  p.push_back({"camera is a directory", "some-folder", "is a directory, not a JSON file", folder("some-folder"), camera});
  p.push_back({"camera nested 100000 deep", "cam.json", "nested deeper than", text_file("cam.json", deep_brackets()), camera});
#ifdef VOLTUNE_PROBE_HEAD
  const auto session = [](const std::string& f) { return error_of(load_session_script(f)); };
  const auto views = [](const std::string& f) { return error_of(sweep::load_views_config(f)); };
  p.push_back({"session step name is a number", "s.json", "steps[0].name: must be a string",
               text_file("s.json", R"({"volume": "ml:8", "steps": [{"name": 3}]})"), session});
  p.push_back({"session step name is null", "s.json", "steps[1].name: must be a string",
               text_file("s.json", R"({"volume": "ml:8", "steps": [{"name": "a"}, {"name": null}]})"), session});
  p.push_back({"session: the third step's sampleDist is bad", "s.json", "steps[2].params: sampleDist = -1 is out of range",
               text_file("s.json", R"({"volume": "ml:8", "steps": [{"name": "a", "frames": 3},
                  {"name": "b", "params": {"imageFactor": 2}}, {"name": "c", "params": {"sampleDist": -1}}]})"),
               session});
  p.push_back({"session is a directory", "some-folder", "is a directory, not a JSON file", folder("some-folder"), session});
  p.push_back({"session with a duplicate key", "s.json", "line 2: duplicate key 'steps'",
               text_file("s.json", "{\"volume\": \"ml:8\", \"steps\": [{}],\n \"steps\": [{}]}"), session});
  p.push_back({"session nested 100000 deep", "s.json", "nested deeper than", text_file("s.json", deep_brackets()), session});
  p.push_back({"views with a duplicate key", "v.json", "duplicate key 'camera'",
               text_file("v.json", R"({"volume": "ml:8", "views": [{"name": "a", "camera": "orbit:0,0", "camera": "orbit:1,1"}]})"),
               views});
  p.push_back({"views is a directory", "some-folder", "is a directory, not a JSON file", folder("some-folder"), views});
#endif
  return p;
}

// Runs probe.setup in a fresh folder under `root`, then probe.load in a
// forked child; the parent collects what the child reports through a pipe.
// `after` runs in the child after the load is measured (a leak check).
inline Outcome run_isolated(const Probe& probe, const fs::path& root, const std::function<void()>& after = {}) {
  static int counter = 0;
  const fs::path dir = root / ("probe_" + std::to_string(counter++));
  fs::create_directories(dir);
  if (probe.setup) probe.setup(dir);
  Outcome out;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) out.bytes_on_disk += entry.file_size();
  }
  const std::string path = probe.file.empty() ? std::string() : (dir / probe.file).string();

  int fds[2];
  if (::pipe(fds) != 0) return out;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    // The test framework's handlers would report a crash of the child as a
    // failure of its own copy of the test run; the parent reports it instead.
    for (const int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGILL, SIGFPE}) std::signal(sig, SIG_DFL);
    rusage start{};
    ::getrusage(RUSAGE_SELF, &start);
    const auto t0 = std::chrono::steady_clock::now();
    const std::optional<std::string> message = probe.load(path);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rusage finish{};
    ::getrusage(RUSAGE_SELF, &finish);
    const long growth = finish.ru_maxrss - start.ru_maxrss;
    if (after) after();
    const char loaded = message ? 0 : 1;
    const std::string text = message.value_or("");
    const std::uint64_t length = text.size();
    std::string report;
    report.append(&loaded, 1);
    report.append(reinterpret_cast<const char*>(&seconds), sizeof seconds);
    report.append(reinterpret_cast<const char*>(&growth), sizeof growth);
    report.append(reinterpret_cast<const char*>(&length), sizeof length);
    report += text;
    for (std::size_t done = 0; done < report.size();) {
      const ssize_t n = ::write(fds[1], report.data() + done, report.size() - done);
      if (n <= 0) ::_exit(3);
      done += static_cast<std::size_t>(n);
    }
    ::close(fds[1]);
    ::_exit(0);  // no atexit handlers of the test framework in the child
  }
  ::close(fds[1]);
  std::string report;
  char buffer[4096];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof buffer)) > 0;) report.append(buffer, static_cast<std::size_t>(n));
  ::close(fds[0]);
  if (pid < 0) return out;
  ::waitpid(pid, &out.wait_status, 0);
  constexpr std::size_t fixed = 1 + sizeof(double) + sizeof(long) + sizeof(std::uint64_t);
  if (!WIFEXITED(out.wait_status) || WEXITSTATUS(out.wait_status) != 0 || report.size() < fixed) return out;
  std::uint64_t length = 0;
  out.loaded = report[0] != 0;
  std::memcpy(&out.seconds, report.data() + 1, sizeof(double));
  std::memcpy(&out.rss_growth_kib, report.data() + 1 + sizeof(double), sizeof(long));
  std::memcpy(&length, report.data() + 1 + sizeof(double) + sizeof(long), sizeof length);
  if (report.size() != fixed + length) return out;
  out.message = report.substr(fixed);
  out.completed = true;
  fs::remove_all(dir);
  return out;
}

}  // namespace voltune::probe
