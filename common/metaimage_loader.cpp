// MetaImage (.mhd with a detached data file, .mha with LOCAL data): a small
// "Key = Value" header parser plus zlib for CompressedData.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <tuple>
#include <vector>

#include <zlib.h>

#include "common/volume_detail.hpp"
#include "common/volume_access.hpp"
#include "common/volume_io.hpp"

namespace voltune {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return {};
  const auto end = s.find_last_not_of(" \t\r\n");
  return s.substr(begin, end - begin + 1);
}

struct Header {
  std::map<std::string, std::string> fields;  // lower-case key -> value
  std::map<std::string, std::string> names;   // lower-case key -> the key as written
  std::uint64_t end = 0;                      // byte offset just past the header
  const std::string* find(const std::string& key) const {
    const auto it = fields.find(key);
    return it == fields.end() ? nullptr : &it->second;
  }
};

// MetaImage headers are a few hundred bytes; these bounds keep a binary or
// hostile file from being read as one endless line.
constexpr std::size_t kMaxHeaderBytes = std::size_t{1} << 20;
constexpr std::size_t kMaxHeaderLines = 1000;

// Reads "Key = Value" lines up to and including ElementDataFile, which the
// format requires to be the last header field. At most kMaxHeaderBytes are
// read, whatever the file's size.
Result<Header> read_header(const std::string& path) {
  auto size = detail::file_size(path);  // errno-style message; directories refused
  if (!size) return size.error();
  const std::size_t length = static_cast<std::size_t>(std::min<std::uint64_t>(*size, kMaxHeaderBytes));
  std::string text(length, '\0');
  if (auto read = detail::read_exact(path, 0, text.data(), length); !read) return read.error();
  const bool whole_file = length == *size;
  Header header;
  std::size_t pos = 0;
  for (std::size_t n = 0; n < kMaxHeaderLines && pos < text.size(); ++n) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos && !whole_file) {
      return make_error("MetaImage '" + path + "': no ElementDataFile field in the first " +
                        std::to_string(kMaxHeaderBytes) + " bytes");
    }
    const std::size_t next = eol == std::string::npos ? text.size() : eol + 1;
    const std::string line = text.substr(pos, next - pos);
    pos = next;
    const auto eq = line.find('=');
    if (eq == std::string::npos) {
      if (trim(line).empty()) continue;
      return make_error("MetaImage '" + path + "': line " + std::to_string(n + 1) +
                        " is not 'Key = Value'");
    }
    const std::string key = lower(trim(line.substr(0, eq)));
    header.names.emplace(key, trim(line.substr(0, eq)));
    if (!header.fields.emplace(key, trim(line.substr(eq + 1))).second) {
      return make_error("MetaImage '" + path + "': line " + std::to_string(n + 1) + ": " +
                        trim(line.substr(0, eq)) + " is given twice");
    }
    if (key == "elementdatafile") {
      header.end = pos;  // LOCAL data starts right after this line
      return header;
    }
  }
  return make_error("MetaImage '" + path + "': no ElementDataFile field in the header");
}

Result<std::vector<std::string>> words(const Header& h, const std::string& key, const std::string& path) {
  const std::string* text = h.find(key);
  if (!text) return make_error("MetaImage '" + path + "': missing field " + key);
  std::istringstream in(*text);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// Whole numbers as MetaIO writes them ("256", "-1"): no exponents, so a size
// like 1e300 is refused instead of being cast out of range.
Result<std::vector<std::int64_t>> integers(const Header& h, const std::string& key,
                                           const std::string& path) {
  auto w = words(h, key, path);
  if (!w) return w.error();
  std::vector<std::int64_t> values;
  for (const auto& word : *w) {
    std::int64_t v = 0;
    const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
    if (ec != std::errc{} || end != word.data() + word.size()) {
      return make_error("MetaImage '" + path + "': " + h.names.at(key) + " = " + *h.find(key) +
                        ": '" + word + "' is not a whole number");
    }
    values.push_back(v);
  }
  return values;
}

Result<std::vector<double>> numbers(const Header& h, const std::string& key,
                                    const std::string& path) {
  auto w = words(h, key, path);
  if (!w) return w.error();
  std::vector<double> values;
  for (const auto& word : *w) {
    double v = 0.0;
    const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
    if (ec != std::errc{} || end != word.data() + word.size() || !std::isfinite(v)) {
      return make_error("MetaImage '" + path + "': bad number in " + h.names.at(key) + " = " + *h.find(key));
    }
    values.push_back(v);
  }
  return values;
}

Result<bool> boolean(const Header& h, const std::string& key, const std::string& path) {
  const std::string* text = h.find(key);
  if (!text) return false;
  const std::string v = lower(*text);
  if (v == "true" || v == "1") return true;
  if (v == "false" || v == "0") return false;
  return make_error("MetaImage '" + path + "': " + key + " = " + *text + " is not True or False");
}

Result<SourceType> element_type(const Header& h, const std::string& path) {
  const std::string* text = h.find("elementtype");
  if (!text) return make_error("MetaImage '" + path + "': missing ElementType");
  const std::string t = lower(*text);
  if (t == "met_uchar") return SourceType::UInt8;
  if (t == "met_ushort") return SourceType::UInt16;
  if (t == "met_short") return SourceType::Int16;
  if (t == "met_float") return SourceType::Float32;
  return make_error("MetaImage '" + path + "': unsupported ElementType " + *text +
                    " (supported: MET_UCHAR, MET_USHORT, MET_SHORT, MET_FLOAT)");
}

struct Layout {
  std::array<std::uint32_t, 3> dims{};
  SourceType type = SourceType::UInt8;
  glm::dvec3 spacing{1.0, 1.0, 1.0};
  bool big_endian = false;
  bool compressed = false;
  std::int64_t compressed_size = -1;  // -1: unknown, rest of the file
  std::int64_t header_size = 0;       // bytes to skip; -1: data at the end
  bool local = false;
  std::string data_path;
};

Result<Layout> parse_layout(const Header& h, const std::string& path) {
  const auto fail = [&](const std::string& what) {
    return make_error("MetaImage '" + path + "': " + what);
  };
  Layout L;
  if (const std::string* object = h.find("objecttype"); object && lower(*object) != "image") {
    return fail("ObjectType " + *object + " is not Image");
  }
  if (auto ndims = integers(h, "ndims", path); !ndims) {
    return ndims.error();
  } else if (ndims->size() != 1 || (*ndims)[0] != 3) {
    return fail("NDims = " + *h.find("ndims") + " is not supported (need a 3-D volume)");
  }
  auto dims = integers(h, "dimsize", path);
  if (!dims) return dims.error();
  if (dims->size() != 3) return fail("DimSize must have 3 values");
  for (std::size_t a = 0; a < 3; ++a) {
    const std::int64_t d = (*dims)[a];
    if (d < 1 || d > std::int64_t{0xffffffff}) {
      return fail("DimSize = " + *h.find("dimsize") + " must be 3 integers in 1..4294967295");
    }
    L.dims[a] = static_cast<std::uint32_t>(d);
  }
  auto type = element_type(h, path);
  if (!type) return type.error();
  L.type = *type;
  if (const std::string* channels = h.find("elementnumberofchannels");
      channels && trim(*channels) != "1") {
    return fail("ElementNumberOfChannels = " + *channels + " is not supported (need 1)");
  }
  const std::string spacing_key = h.find("elementspacing") ? "elementspacing" : "elementsize";
  if (h.find(spacing_key)) {
    auto spacing = numbers(h, spacing_key, path);
    if (!spacing) return spacing.error();
    if (spacing->size() != 3) return fail("ElementSpacing must have 3 values");
    for (std::size_t a = 0; a < 3; ++a) {
      if (!((*spacing)[a] > 0.0)) {
        return fail(h.names.at(spacing_key) + " = " + *h.find(spacing_key) + " is not a voxel spacing (3 numbers > 0)");
      }
      L.spacing[static_cast<glm::length_t>(a)] = (*spacing)[a];
    }
  }
  const std::string order_key =
      h.find("binarydatabyteordermsb") ? "binarydatabyteordermsb" : "elementbyteordermsb";
  auto msb = boolean(h, order_key, path);
  if (!msb) return msb.error();
  L.big_endian = *msb;
  auto compressed = boolean(h, "compresseddata", path);
  if (!compressed) return compressed.error();
  L.compressed = *compressed;
  // Byte counts up to 2^62: far beyond any file, and sums of two never wrap.
  constexpr std::int64_t max_bytes = std::int64_t{1} << 62;
  for (const auto& [key, target, lowest] : {std::tuple{"compresseddatasize", &L.compressed_size, std::int64_t{0}},
                                            std::tuple{"headersize", &L.header_size, std::int64_t{-1}}}) {
    if (!h.find(key)) continue;
    auto value = integers(h, key, path);
    if (!value) return value.error();
    if (value->size() != 1 || (*value)[0] < lowest || (*value)[0] > max_bytes) {
      return fail(h.names.at(key) + " = " + *h.find(key) + " is not a byte count");
    }
    *target = (*value)[0];
  }
  const std::string file = *h.find("elementdatafile");
  if (lower(file) == "local") {
    L.local = true;
    L.data_path = path;
  } else if (lower(file).rfind("list", 0) == 0 || file.find(' ') != std::string::npos) {
    return fail("ElementDataFile = " + file + " (LIST or file patterns) is not supported");
  } else if (file.empty()) {
    return fail("ElementDataFile is empty");
  } else {
    const std::filesystem::path p(file);
    L.data_path = p.is_absolute() ? file : (std::filesystem::path(path).parent_path() / p).string();
  }
  return L;
}

// Where the data starts in L.data_path and how many bytes from there on the
// file has, for data of `stored` bytes. All in checked arithmetic: a header's
// HeaderSize or DimSize near 2^64 must not wrap the bounds checks.
struct Span {
  std::uint64_t offset = 0;
  std::uint64_t available = 0;  // bytes from offset to the end of the file
};

Result<Span> data_span(const Layout& L, const Header& h, std::uint64_t stored, std::uint64_t file_size,
                       const std::string& path) {
  const std::uint64_t base = L.local ? h.end : 0;
  if (L.header_size >= 0) {
    const auto offset = detail::checked_add(base, static_cast<std::uint64_t>(L.header_size));
    if (!offset || *offset > file_size) {
      return make_error("MetaImage '" + path + "': HeaderSize = " + std::to_string(L.header_size) +
                        " is past the end of '" + L.data_path + "' (" + std::to_string(file_size) +
                        " bytes)");
    }
    return Span{*offset, file_size - *offset};
  }
  // HeaderSize = -1: the data is the last `stored` bytes of the file.
  const std::uint64_t after_header = detail::bytes_after(file_size, base);
  if (after_header < stored) {
    return make_error("MetaImage '" + path + "': data in '" + L.data_path + "' truncated: expected " +
                      std::to_string(stored) + " bytes, got " + std::to_string(after_header));
  }
  return Span{file_size - stored, stored};
}

Result<std::vector<std::byte>> read_plain(const Layout& L, const Header& h, std::uint64_t expected,
                                          std::uint64_t file_size, const std::string& path) {
  auto span = data_span(L, h, expected, file_size, path);
  if (!span) return span.error();
  if (span->available > expected) {
    // Trailing bytes after the voxels mean the header does not describe the file.
    return make_error("MetaImage '" + path + "': data in '" + L.data_path +
                      "' is larger than DimSize/ElementType say: expected " +
                      std::to_string(expected) + " bytes, got " + std::to_string(span->available));
  }
  if (span->available < expected) {  // checked before allocating
    return make_error("MetaImage '" + path + "': data in '" + L.data_path +
                      "' truncated: expected " + std::to_string(expected) + " bytes, got " +
                      std::to_string(span->available));
  }
  std::vector<std::byte> out(static_cast<std::size_t>(expected));
  auto read = detail::read_exact(L.data_path, span->offset, out.data(), out.size());
  if (!read) return read.error();
  return out;
}

Result<std::vector<std::byte>> read_compressed(const Layout& L, const Header& h,
                                               std::uint64_t expected, std::uint64_t file_size,
                                               const std::string& path) {
  if (L.header_size < 0 && L.compressed_size < 0) {
    return make_error("MetaImage '" + path +
                      "': HeaderSize = -1 with compressed data needs CompressedDataSize");
  }
  std::uint64_t packed = 0;
  std::uint64_t offset = 0;
  if (L.header_size >= 0) {
    auto span = data_span(L, h, 0, file_size, path);
    if (!span) return span.error();
    offset = span->offset;
    packed = L.compressed_size >= 0 ? static_cast<std::uint64_t>(L.compressed_size) : span->available;
    if (packed > span->available) {  // before allocating the input buffer
      return make_error("MetaImage '" + path + "': compressed data in '" + L.data_path +
                        "' truncated: CompressedDataSize = " + std::to_string(packed) + ", got " +
                        std::to_string(span->available) + " bytes");
    }
  } else {
    packed = static_cast<std::uint64_t>(L.compressed_size);
    auto span = data_span(L, h, packed, file_size, path);
    if (!span) return span.error();
    offset = span->offset;
  }
  // zlib cannot expand more than about 1032:1; refuse before allocating, so
  // the output buffer is bounded by the file's real size too.
  if (expected / 1032 > packed + 64) {
    return make_error("MetaImage '" + path + "': " + std::to_string(packed) +
                      " compressed bytes cannot hold the expected " + std::to_string(expected));
  }
  std::vector<Bytef> in(static_cast<std::size_t>(packed));
  auto read = detail::read_exact(L.data_path, offset, in.data(), in.size());
  if (!read) return read.error();
  std::vector<std::byte> out(static_cast<std::size_t>(expected));
  uLongf out_size = static_cast<uLongf>(expected);
  const int rc = uncompress(reinterpret_cast<Bytef*>(out.data()), &out_size, in.data(),
                            static_cast<uLong>(in.size()));
  if (rc == Z_OK && out_size == expected) return out;
  if (rc == Z_OK) {
    return make_error("MetaImage '" + path + "': compressed data truncated: expected " +
                      std::to_string(expected) + " bytes, got " + std::to_string(out_size));
  }
  const char* why = rc == Z_BUF_ERROR    ? "truncated data, or more data than DimSize says"
                    : rc == Z_DATA_ERROR ? "corrupt zlib data"
                                         : "zlib failure";
  return make_error("MetaImage '" + path + "': cannot uncompress " + std::to_string(packed) +
                    " bytes to the expected " + std::to_string(expected) + " (" + why + ")");
}

Result<std::vector<std::byte>> read_data(const Layout& L, const Header& h, std::uint64_t expected,
                                         const std::string& path) {
  auto size = detail::file_size(L.data_path);
  if (!size) return make_error("MetaImage '" + path + "': " + size.error().message);
  return L.compressed ? read_compressed(L, h, expected, *size, path)
                      : read_plain(L, h, expected, *size, path);
}

}  // namespace

Result<Volume> load_metaimage(const std::string& path) {
  auto header = read_header(path);
  if (!header) return header.error();
  auto layout = parse_layout(*header, path);
  if (!layout) return layout.error();
  auto count = detail::checked_voxel_count(layout->dims, path);
  if (!count) return count.error();
  const std::size_t element = detail::source_type_size(layout->type);
  if (auto s = check_volume_bytes(std::uint64_t{*count} * element, path); !s) return s.error();
  auto bytes = read_data(*layout, *header, *count * element, path);
  if (!bytes) return bytes.error();
  if (detail::needs_swap(layout->big_endian)) detail::swap_bytes(bytes->data(), *count, element);
  return detail::volume_from_buffer(std::move(*bytes), layout->type, layout->dims, layout->spacing, path);
}

}  // namespace voltune
