// VTK XML image data (.vti, vtkXMLImageDataWriter): the XML is read with
// pugixml, the array's data here. Layouts: inline ASCII, inline base64
// ("binary"), appended raw or base64, each binary one optionally in zlib
// blocks (vtkZLibDataCompressor); UInt32 or UInt64 headers; either byte order.
//
// Appended raw data is not XML, so only the part of the file before it is
// parsed: the file is read up to the '_' after <AppendedData ...> and the
// open elements are closed by hand. Every size a header gives is checked
// against what the file holds before anything of that size is allocated.
#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <sstream>
#include <type_traits>
#include <utility>
#include <vector>

#include <pugixml.hpp>
#include <zlib.h>

#include "common/base64.hpp"
#include "common/volume_detail.hpp"
#include "common/volume_access.hpp"
#include "common/volume_io.hpp"

namespace voltune {

namespace {

enum class VtkType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };

struct TypeInfo {
  std::string_view name;
  VtkType type;
  std::size_t size;
};

constexpr TypeInfo kTypes[] = {
    {"Int8", VtkType::Int8, 1},     {"UInt8", VtkType::UInt8, 1},     {"Int16", VtkType::Int16, 2},
    {"UInt16", VtkType::UInt16, 2}, {"Int32", VtkType::Int32, 4},     {"UInt32", VtkType::UInt32, 4},
    {"Int64", VtkType::Int64, 8},   {"UInt64", VtkType::UInt64, 8},   {"Float32", VtkType::Float32, 4},
    {"Float64", VtkType::Float64, 8},
};

const TypeInfo* find_type(std::string_view name) {
  for (const auto& t : kTypes) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

// Calls fn(T{}) with the C++ type of t.
template <class Fn>
auto with_type(VtkType t, Fn&& fn) {
  switch (t) {
    case VtkType::Int8: return fn(std::int8_t{});
    case VtkType::UInt8: return fn(std::uint8_t{});
    case VtkType::Int16: return fn(std::int16_t{});
    case VtkType::UInt16: return fn(std::uint16_t{});
    case VtkType::Int32: return fn(std::int32_t{});
    case VtkType::UInt32: return fn(std::uint32_t{});
    case VtkType::Int64: return fn(std::int64_t{});
    case VtkType::UInt64: return fn(std::uint64_t{});
    case VtkType::Float32: return fn(float{});
    case VtkType::Float64: return fn(double{});
  }
  return fn(std::uint8_t{});
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

std::vector<std::string_view> split_words(std::string_view text) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && is_space(text[i])) ++i;
    const std::size_t begin = i;
    while (i < text.size() && !is_space(text[i])) ++i;
    if (i > begin) out.push_back(text.substr(begin, i - begin));
  }
  return out;
}

std::string quoted(std::string_view s) {
  constexpr std::size_t kMax = 64;  // attribute values in messages, shortened
  std::string out(s.substr(0, kMax));
  if (s.size() > kMax) out += "...";
  return "'" + out + "'";
}

// --------------------------------------------------------------------------
// The file up to its appended data.

struct FileHead {
  std::string xml;                 // what pugixml parses (modified in place)
  std::uint64_t file_size = 0;
  bool appended = false;           // an <AppendedData> element with data
  std::uint64_t data_start = 0;    // file offset just past the '_'
};

constexpr std::string_view kAppendedTag = "<AppendedData";
constexpr std::size_t kMaxAppendedTag = 4096;  // bytes from "<AppendedData" to its '_'

Result<FileHead> read_head(const std::string& path) {
  auto size = detail::file_size(path);  // errno-style message; directories refused
  if (!size) return size.error();
  auto file = detail::open_file(path);
  if (!file) return file.error();
  FileHead head;
  head.file_size = *size;
  std::string text;
  const auto read_more = [&](std::size_t want) -> Status {
    const std::size_t old = text.size();
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(want, *size - old));
    text.resize(old + n);
    if (n > 0 && std::fread(text.data() + old, 1, n, file->get()) != n) {
      return make_error("'" + path + "': read error or file shrank while reading");
    }
    return ok_status();
  };
  constexpr std::size_t kChunk = std::size_t{1} << 16;
  std::size_t tag = std::string::npos;
  while (text.size() < *size) {
    const std::size_t searched = text.size();
    if (auto s = read_more(kChunk); !s) return s.error();
    tag = text.find(kAppendedTag, searched >= kAppendedTag.size() ? searched - kAppendedTag.size() + 1 : 0);
    if (tag != std::string::npos) break;
  }
  if (tag == std::string::npos) {  // no appended data: the whole file is XML
    head.xml = std::move(text);
    return head;
  }
  if (text.size() < tag + kMaxAppendedTag) {
    if (auto s = read_more(tag + kMaxAppendedTag - text.size()); !s) return s.error();
  }
  const std::size_t gt = text.find('>', tag);
  if (gt == std::string::npos || gt - tag > kMaxAppendedTag) {
    return make_error("'" + path + "': <AppendedData> start tag not closed by '>'");
  }
  if (text[gt - 1] == '/') {  // <AppendedData .../>: no data
    text.resize(gt + 1);
    head.xml = std::move(text) + "</VTKFile>";
    return head;
  }
  std::size_t underscore = gt + 1;
  while (underscore < text.size() && is_space(text[underscore])) ++underscore;
  if (underscore >= text.size() || text[underscore] != '_') {
    return make_error("'" + path + "': <AppendedData> does not start with '_' (byte " +
                      std::to_string(underscore) + ")");
  }
  head.appended = true;
  head.data_start = underscore + 1;
  text.resize(gt + 1);
  head.xml = std::move(text) + "</AppendedData></VTKFile>";
  return head;
}

// --------------------------------------------------------------------------
// Byte streams of one array: raw bytes in the file, or base64 text.

class Stream {
 public:
  virtual ~Stream() = default;
  // At least as many bytes as are left (exact for raw data), for checks
  // before allocating.
  virtual std::uint64_t left() const = 0;
  // The next n bytes; an Error (without the file name) when there are fewer.
  virtual Status read(void* out, std::size_t n) = 0;
};

class RawStream final : public Stream {
 public:
  RawStream(std::string path, std::uint64_t pos, std::uint64_t end) : path_(std::move(path)), pos_(pos), end_(end) {}
  std::uint64_t left() const override { return detail::bytes_after(end_, pos_); }
  Status read(void* out, std::size_t n) override {
    if (n > left()) {
      return make_error("truncated: needs " + std::to_string(n) + " bytes at byte " + std::to_string(pos_) +
                        ", the file has " + std::to_string(left()));
    }
    if (auto s = detail::read_exact(path_, pos_, out, n); !s) return s.error();
    pos_ += n;
    return ok_status();
  }

 private:
  std::string path_;
  std::uint64_t pos_;
  std::uint64_t end_;
};

// Base64 as VTK writes it: one padded group, or several one after another
// (a compressed array's header and its blocks are encoded separately).
class Base64Stream final : public Stream {
 public:
  explicit Base64Stream(std::string_view text) : text_(text) {}
  std::uint64_t left() const override { return (surplus_.size() - used_) + (text_.size() - pos_) / 4 * 3; }
  Status read(void* out, std::size_t n) override {
    auto* dst = static_cast<std::uint8_t*>(out);
    std::size_t done = std::min(n, surplus_.size() - used_);
    if (done > 0) std::memcpy(dst, surplus_.data() + used_, done);
    used_ += done;
    while (done < n) {
      const std::size_t rest = text_.size() - pos_;
      const std::size_t want = (n - done + 2) / 3 * 4;
      std::string_view chunk = text_.substr(pos_, std::min(want, rest));
      if (const auto eq = chunk.find('='); eq != std::string_view::npos) {
        chunk = chunk.substr(0, std::min(chunk.size(), (eq / 4 + 1) * 4));  // the end of this group
      }
      if (chunk.empty() || chunk.size() % 4 != 0) {
        return make_error("base64 data truncated: needs " + std::to_string(n) + " bytes, " +
                          std::to_string(done) + " there (character " + std::to_string(pos_) + " of " +
                          std::to_string(text_.size()) + ")");
      }
      auto bytes = base64_decode(chunk, "base64 data from character " + std::to_string(pos_));
      if (!bytes) return bytes.error();
      pos_ += chunk.size();
      const std::size_t take = std::min(bytes->size(), n - done);
      std::memcpy(dst + done, bytes->data(), take);
      done += take;
      surplus_.assign(bytes->begin() + static_cast<std::ptrdiff_t>(take), bytes->end());
      used_ = 0;
    }
    return ok_status();
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::vector<std::uint8_t> surplus_;  // decoded bytes past the last read
  std::size_t used_ = 0;
};

// --------------------------------------------------------------------------
// The file's layout.

struct Layout {
  bool big_endian = false;
  std::size_t header_size = 4;  // UInt32 or UInt64 block headers
  bool zlib = false;
  std::array<std::uint32_t, 3> dims{};
  glm::dvec3 spacing{1.0, 1.0, 1.0};
  glm::dvec3 origin{0.0, 0.0, 0.0};  // read and checked; Volume has no origin
};

struct Loader {
  const std::string& path;
  const VtiOptions& options;

  Error fail(const std::string& what) const { return make_error("'" + path + "': " + what); }

  template <class T>
  Result<std::vector<T>> numbers(const pugi::xml_node& node, const char* key, std::size_t count) const {
    const pugi::xml_attribute a = node.attribute(key);
    const std::string_view text = a.value();
    const auto words = split_words(text);
    const std::string where = std::string(node.name()) + " " + key + "=" + quoted(text);
    if (words.size() != count) return fail(where + ": needs " + std::to_string(count) + " numbers");
    std::vector<T> out;
    for (const auto w : words) {
      T v{};
      const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
      if (ec != std::errc{} || end != w.data() + w.size()) {
        return fail(where + ": " + quoted(w) + " is not " +
                    (std::is_integral_v<T> ? "a whole number" : "a number"));
      }
      if constexpr (std::is_floating_point_v<T>) {
        if (!std::isfinite(v)) return fail(where + ": " + quoted(w) + " is not a finite number");
      }
      out.push_back(v);
    }
    return out;
  }

  Result<std::array<std::int64_t, 6>> extent(const pugi::xml_node& node, const char* key) const {
    if (!node.attribute(key)) return fail(std::string(node.name()) + " has no " + key);
    auto e = numbers<std::int64_t>(node, key, 6);
    if (!e) return e.error();
    return std::array<std::int64_t, 6>{(*e)[0], (*e)[1], (*e)[2], (*e)[3], (*e)[4], (*e)[5]};
  }

  Result<Layout> layout(const pugi::xml_node& root, pugi::xml_node& point_data) const {
    Layout L;
    if (std::string_view(root.name()) != "VTKFile") {
      return fail("not a VTK XML file (the root element is <" + std::string(root.name()) + ">, not <VTKFile>)");
    }
    const std::string_view type = root.attribute("type").value();
    if (type != "ImageData") {
      return fail("VTKFile type " + quoted(type) + " is not ImageData (only VTK image data, .vti, is read here)");
    }
    const std::string_view order = root.attribute("byte_order").value();
    if (order == "BigEndian") {
      L.big_endian = true;
    } else if (!order.empty() && order != "LittleEndian") {
      return fail("byte_order " + quoted(order) + " is neither LittleEndian nor BigEndian");
    }
    const std::string_view header = root.attribute("header_type").value();
    if (header == "UInt64") {
      L.header_size = 8;
    } else if (!header.empty() && header != "UInt32") {
      return fail("header_type " + quoted(header) + " is neither UInt32 nor UInt64");
    }
    const std::string_view compressor = root.attribute("compressor").value();
    if (compressor == "vtkZLibDataCompressor") {
      L.zlib = true;
    } else if (!compressor.empty()) {
      return fail("compressor " + quoted(compressor) + " is not supported (only vtkZLibDataCompressor)");
    }
    const pugi::xml_node image = root.child("ImageData");
    if (!image) return fail("no <ImageData> element");
    auto whole = extent(image, "WholeExtent");
    if (!whole) return whole.error();
    if (image.attribute("Spacing")) {
      auto s = numbers<double>(image, "Spacing", 3);
      if (!s) return s.error();
      L.spacing = {(*s)[0], (*s)[1], (*s)[2]};
    }
    if (image.attribute("Origin")) {
      auto o = numbers<double>(image, "Origin", 3);
      if (!o) return o.error();
      L.origin = {(*o)[0], (*o)[1], (*o)[2]};
    }
    std::size_t pieces = 0;
    for (auto p = image.child("Piece"); p; p = p.next_sibling("Piece")) ++pieces;
    if (pieces != 1) {
      return fail("ImageData has " + std::to_string(pieces) + " Pieces (only files of one Piece are supported)");
    }
    const pugi::xml_node piece = image.child("Piece");
    auto e = extent(piece, "Extent");
    if (!e) return e.error();
    if (*e != *whole) {
      return fail("Piece Extent=" + quoted(piece.attribute("Extent").value()) + " differs from WholeExtent=" +
                  quoted(image.attribute("WholeExtent").value()) + " (only whole-extent pieces are supported)");
    }
    static constexpr const char* kAxis = "xyz";
    for (int a = 0; a < 3; ++a) {
      const std::int64_t lo = (*e)[2 * a];
      const std::int64_t hi = (*e)[2 * a + 1];
      if (hi < lo) {
        return fail("Extent=" + quoted(piece.attribute("Extent").value()) + ": " + kAxis[a] + " runs from " +
                    std::to_string(lo) + " down to " + std::to_string(hi) + " (an inverted extent)");
      }
      const std::uint64_t span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo);  // < 2^64
      if (span >= 0xffffffffull) {
        const std::string points = span == ~std::uint64_t{0} ? "18446744073709551616" : std::to_string(span + 1);
        return fail("Extent=" + quoted(piece.attribute("Extent").value()) + ": " + points + " points along " +
                    kAxis[a] + " (at most 4294967295)");
      }
      L.dims[static_cast<std::size_t>(a)] = static_cast<std::uint32_t>(span + 1);
    }
    point_data = piece.child("PointData");
    return L;
  }

  // The array the user named, the active scalars, or the first point array.
  Result<pugi::xml_node> choose_array(const pugi::xml_node& point_data, const pugi::xml_node& piece) const {
    std::string names;
    std::size_t count = 0;
    for (auto a = point_data.child("DataArray"); a; a = a.next_sibling("DataArray")) {
      names += (count++ ? ", " : "") + quoted(a.attribute("Name").value());
    }
    const auto find = [](const pugi::xml_node& parent, std::string_view name) {
      for (auto a = parent.child("DataArray"); a; a = a.next_sibling("DataArray")) {
        if (a.attribute("Name").value() == name) return a;
      }
      return pugi::xml_node{};
    };
    const auto cell_hint = [&](std::string_view name) -> std::string {
      return find(piece.child("CellData"), name) ? " (it is a CellData array; only PointData arrays are read)" : "";
    };
    const std::string listed = count ? " (PointData arrays: " + names + ")" : " (PointData has no arrays)";
    if (!options.array.empty()) {
      if (auto a = find(point_data, options.array)) return a;
      return fail("no PointData array " + quoted(options.array) + cell_hint(options.array) + listed);
    }
    if (const auto active = point_data.attribute("Scalars")) {
      if (auto a = find(point_data, active.value())) return a;
      return fail("PointData Scalars=" + quoted(active.value()) + " names no array" + listed);
    }
    if (count == 0) {
      const bool cells = static_cast<bool>(piece.child("CellData").child("DataArray"));
      return fail(std::string("no PointData arrays") + (cells ? " (only CellData arrays, which are not read)" : ""));
    }
    return point_data.child("DataArray");
  }
};

// Reads one header word (UInt32 or UInt64) in the file's byte order.
Result<std::uint64_t> header_word(Stream& s, const Layout& L) {
  std::uint8_t b[8] = {};
  if (auto r = s.read(b, L.header_size); !r) return r.error();
  if (detail::needs_swap(L.big_endian)) detail::swap_bytes(b, 1, L.header_size);
  if (L.header_size == 4) {
    std::uint32_t v;
    std::memcpy(&v, b, 4);
    return std::uint64_t{v};
  }
  std::uint64_t v;
  std::memcpy(&v, b, 8);
  return v;
}

std::string count_mismatch(std::uint64_t bytes, const TypeInfo& t, std::uint64_t values) {
  if (bytes % t.size != 0) {
    return std::to_string(bytes) + " bytes, not a whole number of " + std::string(t.name) + " values; extent needs " +
           std::to_string(values);
  }
  return std::to_string(bytes / t.size) + " values, extent needs " + std::to_string(values);
}

// Binary data (raw or base64, plain or zlib blocks) of `values` values of
// type t, in the file's byte order. Errors without the file name.
Result<std::vector<std::byte>> read_binary(Stream& s, const Layout& L, const TypeInfo& t, std::uint64_t values) {
  const std::uint64_t expected = values * t.size;  // the caller checked that this does not overflow
  if (!L.zlib) {
    auto nbytes = header_word(s, L);
    if (!nbytes) return nbytes.error();
    if (*nbytes != expected) return make_error(count_mismatch(*nbytes, t, values));
    if (expected > s.left()) {
      return make_error("truncated: " + std::to_string(expected) + " bytes of data, at most " +
                        std::to_string(s.left()) + " there");
    }
    std::vector<std::byte> out(static_cast<std::size_t>(expected));
    if (auto r = s.read(out.data(), out.size()); !r) return r.error();
    return out;
  }
  std::uint64_t head[3];
  for (auto& w : head) {
    auto v = header_word(s, L);
    if (!v) return make_error("compression header: " + v.error().message);
    w = *v;
  }
  const auto [blocks, block_size, last_size] = head;
  if (blocks > s.left() / L.header_size) {
    return make_error("compression header claims " + std::to_string(blocks) + " blocks, the data holds at most " +
                      std::to_string(s.left()) + " bytes");
  }
  if (blocks > 0 && (block_size == 0 || last_size > block_size)) {
    return make_error("compression header: block size " + std::to_string(block_size) + ", last block size " +
                      std::to_string(last_size) + " (need 0 < last <= block size)");
  }
  std::vector<std::uint64_t> packed(static_cast<std::size_t>(blocks));
  for (auto& p : packed) {
    auto v = header_word(s, L);
    if (!v) return make_error("compression header: " + v.error().message);
    p = *v;
  }
  std::uint64_t total = 0;
  std::uint64_t packed_total = 0;
  for (std::size_t b = 0; b < packed.size(); ++b) {
    const std::uint64_t size = b + 1 == packed.size() && last_size != 0 ? last_size : block_size;
    const auto t1 = detail::checked_add(total, size);
    const auto t2 = detail::checked_add(packed_total, packed[b]);
    if (!t1 || !t2) return make_error("compression header: block sizes overflow");
    total = *t1;
    packed_total = *t2;
  }
  if (total != expected) return make_error(count_mismatch(total, t, values));
  if (packed_total > s.left()) {
    return make_error("truncated: the compressed blocks take " + std::to_string(packed_total) +
                      " bytes, at most " + std::to_string(s.left()) + " there");
  }
  // zlib expands at most about 1032:1: refuse before allocating the output.
  for (std::size_t b = 0; b < packed.size(); ++b) {
    const std::uint64_t size = b + 1 == packed.size() && last_size != 0 ? last_size : block_size;
    if (size / 1032 > packed[b] + 64) {
      return make_error("compressed block " + std::to_string(b) + ": " + std::to_string(packed[b]) +
                        " bytes cannot hold " + std::to_string(size));
    }
  }
  std::vector<std::byte> out(static_cast<std::size_t>(expected));
  std::vector<Bytef> in;
  std::uint64_t at = 0;
  for (std::size_t b = 0; b < packed.size(); ++b) {
    const std::uint64_t size = b + 1 == packed.size() && last_size != 0 ? last_size : block_size;
    in.resize(static_cast<std::size_t>(packed[b]));
    if (auto r = s.read(in.data(), in.size()); !r) return r.error();
    uLongf got = static_cast<uLongf>(size);
    const int rc = uncompress(reinterpret_cast<Bytef*>(out.data() + at), &got, in.data(), static_cast<uLong>(in.size()));
    if (rc != Z_OK || got != size) {
      const char* why = rc == Z_OK          ? "fewer bytes than the header says"
                        : rc == Z_BUF_ERROR  ? "truncated, or more bytes than the header says"
                        : rc == Z_DATA_ERROR ? "corrupt zlib data"
                                             : "zlib failure";
      return make_error("compressed block " + std::to_string(b) + " of " + std::to_string(blocks) +
                        ": cannot inflate " + std::to_string(packed[b]) + " bytes to " + std::to_string(size) +
                        " (" + why + ")");
    }
    at += size;
  }
  return out;
}

// Inline ASCII values, in native byte order. Errors without the file name.
Result<std::vector<std::byte>> read_ascii(std::string_view text, const TypeInfo& t, std::uint64_t values) {
  return with_type(t.type, [&](auto tag) -> Result<std::vector<std::byte>> {
    using T = decltype(tag);
    std::vector<T> out;
    out.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(values, text.size() / 2 + 1)));
    std::size_t i = 0;
    while (true) {
      while (i < text.size() && is_space(text[i])) ++i;
      if (i == text.size()) break;
      const std::size_t begin = i;
      while (i < text.size() && !is_space(text[i])) ++i;
      const std::string_view w = text.substr(begin, i - begin);
      if (out.size() == values) {
        return make_error("more than " + std::to_string(values) + " values, extent needs " + std::to_string(values));
      }
      T v{};
      if constexpr (std::is_integral_v<T>) {
        const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
        if (ec != std::errc{} || end != w.data() + w.size()) {
          return make_error("value " + std::to_string(out.size()) + " " + quoted(w) + " is not a " +
                            std::string(t.name));
        }
      } else {
        // Straight from the text, correctly rounded: VTK's 17-digit values
        // come back as the very floats (or doubles) it wrote.
        const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
        if (ec == std::errc::result_out_of_range && end == w.data() + w.size()) {
          // Underflow (a subnormal or 0) is a value; overflow is refused.
          double d = 0.0;
          const bool as_double = std::is_same_v<T, float> &&
                                 std::from_chars(w.data(), w.data() + w.size(), d).ec == std::errc{};
          const bool tiny = as_double ? std::fabs(d) <= static_cast<double>(std::numeric_limits<float>::max())
                                      : w.find("e-") != std::string_view::npos || w.find("E-") != std::string_view::npos;
          if (!tiny) {
            return make_error("value " + std::to_string(out.size()) + " " + quoted(w) + " is outside the " +
                              std::string(t.name) + " range");
          }
          v = as_double ? static_cast<T>(d) : (w.front() == '-' ? -T{0} : T{0});
        } else if (ec != std::errc{} || end != w.data() + w.size()) {
          return make_error("value " + std::to_string(out.size()) + " " + quoted(w) + " is not a number");
        }
      }
      out.push_back(v);
    }
    if (out.size() != values) {
      return make_error(std::to_string(out.size()) + " values, extent needs " + std::to_string(values));
    }
    std::vector<std::byte> bytes(out.size() * sizeof(T));
    if (!bytes.empty()) std::memcpy(bytes.data(), out.data(), bytes.size());
    return bytes;
  });
}

template <class T>
T value_at(const std::vector<std::byte>& data, std::size_t i) {
  T v;
  std::memcpy(&v, data.data() + i * sizeof(T), sizeof(T));
  return v;
}

template <class To, class From>
std::vector<std::byte> convert(const std::vector<std::byte>& data, std::size_t n) {
  std::vector<std::byte> out(n * sizeof(To));
  for (std::size_t i = 0; i < n; ++i) {
    const To v = static_cast<To>(value_at<From>(data, i));
    std::memcpy(out.data() + i * sizeof(To), &v, sizeof(To));
  }
  return out;
}

// Types the Volume does not store are converted: Int8 to Int16; wider
// integers to the narrowest of UInt8, UInt16, Int16 that holds their range
// (exact), else Float32 (exact up to 2^24); Float64 to Float32.
Result<Volume> to_volume(std::vector<std::byte>&& data, const TypeInfo& t, const Layout& L, const std::string& path,
                         const std::string& array) {
  const std::size_t n = std::size_t{L.dims[0]} * L.dims[1] * L.dims[2];
  const auto done = [&](std::vector<std::byte>&& bytes, SourceType type) {
    return detail::volume_from_buffer(std::move(bytes), type, L.dims, L.spacing, path);
  };
  switch (t.type) {
    case VtkType::UInt8: return done(std::move(data), SourceType::UInt8);
    case VtkType::UInt16: return done(std::move(data), SourceType::UInt16);
    case VtkType::Int16: return done(std::move(data), SourceType::Int16);
    case VtkType::Float32: return done(std::move(data), SourceType::Float32);
    case VtkType::Int8: return done(convert<std::int16_t, std::int8_t>(data, n), SourceType::Int16);
    case VtkType::Float64: {
      for (std::size_t i = 0; i < n; ++i) {
        const double v = value_at<double>(data, i);
        if (std::isfinite(v) && std::fabs(v) > static_cast<double>(std::numeric_limits<float>::max())) {
          std::ostringstream text;  // 1e+300, not 300 digits
          text << v;
          return make_error("'" + path + "': DataArray " + quoted(array) + ": Float64 value " + text.str() +
                            " (voxel " + std::to_string(i) + ") is outside the float32 range the volume stores");
        }
      }
      std::vector<std::byte> out(n * sizeof(float));
      for (std::size_t i = 0; i < n; ++i) {
        const double d = value_at<double>(data, i);
        const float v = std::isnan(d)   ? std::numeric_limits<float>::quiet_NaN()
                        : std::isinf(d) ? (d > 0 ? 1.0f : -1.0f) * std::numeric_limits<float>::infinity()
                                        : static_cast<float>(d);
        std::memcpy(out.data() + i * sizeof(float), &v, sizeof(float));
      }
      return done(std::move(out), SourceType::Float32);
    }
    default:
      return with_type(t.type, [&](auto tag) -> Result<Volume> {
        using T = decltype(tag);
        if constexpr (!std::is_integral_v<T>) {
          return make_error("'" + path + "': internal error: no conversion for " + std::string(t.name));
        } else {
          T lo = std::numeric_limits<T>::max();
          T hi = std::numeric_limits<T>::lowest();
          for (std::size_t i = 0; i < n; ++i) {
            const T v = value_at<T>(data, i);
            lo = std::min(lo, v);
            hi = std::max(hi, v);
          }
          const auto within = [&](auto low, auto high) {
            return std::cmp_greater_equal(lo, low) && std::cmp_less_equal(hi, high);
          };
          if (within(0, 255)) return done(convert<std::uint8_t, T>(data, n), SourceType::UInt8);
          if (within(0, 65535)) return done(convert<std::uint16_t, T>(data, n), SourceType::UInt16);
          if (within(-32768, 32767)) return done(convert<std::int16_t, T>(data, n), SourceType::Int16);
          return done(convert<float, T>(data, n), SourceType::Float32);
        }
      });
  }
}

std::string strip_spaces(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (!is_space(c)) out.push_back(c);
  }
  return out;
}

}  // namespace

Result<Volume> load_vti(const std::string& path, const VtiOptions& options) {
  auto head = read_head(path);
  if (!head) return head.error();
  const Loader loader{path, options};
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed =
      doc.load_buffer_inplace(head->xml.data(), head->xml.size(), pugi::parse_default, pugi::encoding_utf8);
  if (!parsed) {
    return loader.fail(std::string("not valid XML: ") + parsed.description() + " at byte " +
                       std::to_string(parsed.offset));
  }
  pugi::xml_node point_data;
  auto layout = loader.layout(doc.document_element(), point_data);
  if (!layout) return layout.error();
  const pugi::xml_node piece = doc.document_element().child("ImageData").child("Piece");
  auto chosen = loader.choose_array(point_data, piece);
  if (!chosen) return chosen.error();
  const pugi::xml_node array = *chosen;
  const std::string name = array.attribute("Name").value();
  const auto fail = [&](const std::string& what) { return loader.fail("DataArray " + quoted(name) + ": " + what); };

  const std::string_view type_name = array.attribute("type").value();
  const TypeInfo* type = find_type(type_name);
  if (!type) {
    return fail("type " + quoted(type_name) +
                " is not supported (Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64)");
  }
  if (const auto components = array.attribute("NumberOfComponents")) {
    const std::string_view c = components.value();
    if (c != "1") {
      return fail("NumberOfComponents=" + quoted(c) + ": only single-component (scalar) arrays are supported");
    }
  }
  auto count = detail::checked_voxel_count(layout->dims, path);
  if (!count) return count.error();
  // checked_voxel_count keeps count * 4 in size_t; 8-byte types need twice that.
  if (!detail::checked_mul(*count, type->size)) return fail("the extent's byte count overflows");
  if (auto s = check_volume_bytes(std::uint64_t{*count} * type->size, path); !s) return s.error();
  const std::uint64_t values = *count;

  const std::string_view format = array.attribute("format").value();
  Result<std::vector<std::byte>> data = std::vector<std::byte>{};
  std::string appended_text;  // base64 appended data, kept alive for the stream
  if (format == "ascii") {
    data = read_ascii(array.child_value(), *type, values);
  } else if (format == "binary") {
    const std::string text = strip_spaces(array.child_value());
    Base64Stream stream(text);
    data = read_binary(stream, *layout, *type, values);
  } else if (format == "appended") {
    if (!head->appended) return fail("format=\"appended\" but the file has no <AppendedData> with data");
    auto offset = loader.numbers<std::uint64_t>(array, "offset", 1);
    if (!offset) return offset.error();
    const pugi::xml_node appended = doc.document_element().child("AppendedData");
    const std::string_view encoding = appended.attribute("encoding").value();
    const std::uint64_t start = head->data_start;
    if (encoding == "raw") {
      const auto at = detail::checked_add(start, (*offset)[0]);
      if (!at || *at > head->file_size) {
        return fail("offset " + std::to_string((*offset)[0]) + " is past the end of the file (" +
                    std::to_string(head->file_size - start) + " bytes of appended data)");
      }
      RawStream stream(path, *at, head->file_size);
      data = read_binary(stream, *layout, *type, values);
    } else if (encoding == "base64") {
      const std::uint64_t length = head->file_size - start;
      appended_text.resize(static_cast<std::size_t>(length));
      if (auto r = detail::read_exact(path, start, appended_text.data(), appended_text.size()); !r) return r.error();
      if (const auto end = appended_text.rfind("</AppendedData>"); end != std::string::npos) appended_text.resize(end);
      while (!appended_text.empty() && is_space(appended_text.back())) appended_text.pop_back();
      if ((*offset)[0] > appended_text.size()) {
        return fail("offset " + std::to_string((*offset)[0]) + " is past the end of the appended data (" +
                    std::to_string(appended_text.size()) + " characters)");
      }
      Base64Stream stream(std::string_view(appended_text).substr(static_cast<std::size_t>((*offset)[0])));
      data = read_binary(stream, *layout, *type, values);
    } else {
      return loader.fail("AppendedData encoding=" + quoted(encoding) + " is neither raw nor base64");
    }
  } else {
    return fail("format=" + quoted(format) + " is not ascii, binary or appended");
  }
  if (!data) return fail(data.error().message);
  if (format != "ascii" && detail::needs_swap(layout->big_endian)) {
    detail::swap_bytes(data->data(), static_cast<std::size_t>(values), type->size);
  }
  std::vector<std::byte> bytes = std::move(*data);
  appended_text = {};
  return to_volume(std::move(bytes), *type, *layout, path, name);
}

}  // namespace voltune
