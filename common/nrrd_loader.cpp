// NRRD files through Teem: attached or detached headers, raw/gzip encodings
// and multi-file data are all handled by nrrdLoad; we only map the result.
// Before Teem sees a file, its header is read here (bounded in bytes and
// lines) and the data it describes is checked against the real size of the
// data files: Teem allocates the whole array from the header's sizes before
// it reads a byte, and parses long headers in quadratic time.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <vector>

#include <teem/nrrd.h>

#include "common/volume_detail.hpp"
#include "common/volume_access.hpp"
#include "common/volume_io.hpp"

namespace voltune {

namespace {

struct NrrdNuker {
  void operator()(Nrrd* n) const { nrrdNuke(n); }
};

// Teem's error accumulator (biff) is global state, so loads are serialised.
std::mutex& teem_mutex() {
  static std::mutex m;
  return m;
}

// Biff gives one line per call level ("[nrrd] fn: text"); the generic
// "trouble" levels are dropped so the message keeps the actual causes.
std::string take_biff_message() {
  char* text = biffGetDone(NRRD);
  const std::string all = text ? text : "";
  std::free(text);
  std::string message;
  std::size_t begin = 0;
  while (begin < all.size()) {
    std::size_t end = all.find('\n', begin);
    if (end == std::string::npos) end = all.size();
    std::string line = all.substr(begin, end - begin);
    begin = end + 1;
    if (line.rfind("[nrrd] ", 0) == 0) line.erase(0, 7);
    const auto colon = line.find(':');
    const std::string detail = colon == std::string::npos ? line : line.substr(colon + 1);
    const auto first = detail.find_first_not_of(' ');
    if (first == std::string::npos || detail.compare(first, 7, "trouble") == 0) continue;
    message += (message.empty() ? "" : "; ") + line;
  }
  return message.empty() ? "unknown Teem error" : message;
}

// What check_header learnt that the Nrrd struct does not keep: whether the
// header gave "spacings" at all (Teem stores NaN both for "nan" and for no
// field).
struct HeaderFacts {
  std::vector<std::uint64_t> sizes;
  bool has_spacings = false;
};

// Axis spacing: from "spacings" (which must then be finite and > 0 on every
// spatial axis), else the length of the space direction, else 1.
Result<double> axis_spacing(const Nrrd& nrrd, unsigned axis, const HeaderFacts& facts,
                            const std::string& path) {
  const NrrdAxisInfo& info = nrrd.axis[axis];
  if (facts.has_spacings) {
    if (std::isfinite(info.spacing) && info.spacing > 0.0) return info.spacing;
    return make_error("NRRD '" + path + "': spacing of axis " + std::to_string(axis) + " is " +
                      std::to_string(info.spacing) + " (must be a finite number > 0)");
  }
  if (nrrd.spaceDim > 0) {
    double sum = 0.0;
    for (unsigned i = 0; i < nrrd.spaceDim; ++i) sum += info.spaceDirection[i] * info.spaceDirection[i];
    const double length = std::sqrt(sum);
    if (length > 0.0 && std::isfinite(length)) return length;
    return make_error("NRRD '" + path + "': space direction of axis " + std::to_string(axis) +
                      " has no finite length > 0 (\"none\" or zero)");
  }
  return 1.0;
}

// Converted voxels straight into the buffer the Volume keeps (no third copy).
template <class T, class U>
std::vector<std::byte> convert(const void* data, std::size_t count) {
  const auto* src = static_cast<const T*>(data);
  std::vector<std::byte> out(count * sizeof(U));
  for (std::size_t i = 0; i < count; ++i) {
    const U u = static_cast<U>(src[i]);
    std::memcpy(out.data() + i * sizeof(U), &u, sizeof(U));
  }
  return out;
}

Result<Volume> volume_from_nrrd(const Nrrd& nrrd, const std::string& path, const HeaderFacts& facts) {
  // A leading axis of size 1 (a 1-component "vector") is accepted as scalar.
  const unsigned first = (nrrd.dim == 4 && nrrd.axis[0].size == 1) ? 1u : 0u;
  if (nrrd.dim - first != 3) {
    return make_error("NRRD '" + path + "': dimension " + std::to_string(nrrd.dim) +
                      " is not supported (need a 3-D scalar volume)");
  }
  std::array<std::uint32_t, 3> dims{};
  glm::dvec3 spacing{};
  for (unsigned a = 0; a < 3; ++a) {
    const std::size_t size = nrrd.axis[first + a].size;
    if (size == 0 || size > 0xffffffffu) {
      return make_error("NRRD '" + path + "': axis " + std::to_string(a) + " size " +
                        std::to_string(size) + " is out of range");
    }
    if (a + first < facts.sizes.size() && facts.sizes[a + first] != size) {
      return make_error("NRRD '" + path + "': Teem read axis " + std::to_string(a) + " size " +
                        std::to_string(size) + ", the header says " + std::to_string(facts.sizes[a + first]));
    }
    dims[a] = static_cast<std::uint32_t>(size);
    auto s = axis_spacing(nrrd, first + a, facts, path);
    if (!s) return s.error();
    spacing[static_cast<glm::length_t>(a)] = *s;
  }
  const std::size_t count = nrrdElementNumber(&nrrd);
  // Teem has already converted the data to host byte order.
  switch (nrrd.type) {
    case nrrdTypeUChar:
      return volume_from_source(nrrd.data, SourceType::UInt8, dims, spacing, path);
    case nrrdTypeUShort:
      return volume_from_source(nrrd.data, SourceType::UInt16, dims, spacing, path);
    case nrrdTypeShort:
      return volume_from_source(nrrd.data, SourceType::Int16, dims, spacing, path);
    case nrrdTypeFloat:
      return volume_from_source(nrrd.data, SourceType::Float32, dims, spacing, path);
    case nrrdTypeChar:  // int8 widens exactly to int16
      return detail::volume_from_buffer(convert<signed char, std::int16_t>(nrrd.data, count),
                                        SourceType::Int16, dims, spacing, path);
    // Wider types become float32 (exact up to 2^24 for integers).
    case nrrdTypeInt:
      return detail::volume_from_buffer(convert<std::int32_t, float>(nrrd.data, count), SourceType::Float32,
                                        dims, spacing, path);
    case nrrdTypeUInt:
      return detail::volume_from_buffer(convert<std::uint32_t, float>(nrrd.data, count), SourceType::Float32,
                                        dims, spacing, path);
    case nrrdTypeDouble: {
      // Doubles beyond float32's range would become Inf; name them as such.
      const auto* src = static_cast<const double*>(nrrd.data);
      for (std::size_t i = 0; i < count; ++i) {
        if (std::isfinite(src[i]) && std::abs(src[i]) > double{std::numeric_limits<float>::max()}) {
          return make_error("NRRD '" + path + "': voxel " + std::to_string(i) + " (" + std::to_string(src[i]) +
                            ") is beyond the float32 range");
        }
      }
      return detail::volume_from_buffer(convert<double, float>(nrrd.data, count), SourceType::Float32, dims,
                                        spacing, path);
    }
    default:
      return make_error("NRRD '" + path + "': unsupported type '" +
                        airEnumStr(nrrdType, nrrd.type) +
                        "' (supported: uchar, char, ushort, short, int, uint, float, double)");
  }
}

// Bounds on the header: real headers have a few dozen lines; Teem parses
// key/value lines in quadratic time (80 000 lines took 12 s), 4096 take
// about 50 ms.
constexpr std::size_t kMaxHeaderBytes = std::size_t{1} << 20;
constexpr std::size_t kMaxHeaderLines = 4096;
constexpr std::size_t kMaxDataFiles = 65536;
// Deflate cannot expand more than about 1032:1. bzip2 and ZRL can (bzip2
// turns 100 MB of zeros into 113 bytes), so the same bound is applied to them
// to keep the memory a file can ask for proportional to its size.
constexpr std::uint64_t kMaxExpansion = 1032;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::vector<std::string> split_words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::optional<std::int64_t> whole_number(const std::string& word) {
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
  if (ec != std::errc{} || end != word.data() + word.size()) return std::nullopt;
  return v;
}

// The file name of data file number `index` for a "data file: FORMAT MIN MAX
// STEP" pattern. Teem hands FORMAT to sprintf, so it must hold exactly one
// integer conversion (%d, %03d, %u...) and nothing else that printf reads.
std::optional<std::string> pattern_name(const std::string& format, std::int64_t index) {
  int conversions = 0;
  char kind = 'd';
  for (std::size_t i = 0; i < format.size(); ++i) {
    if (format[i] != '%') continue;
    if (i + 1 < format.size() && format[i + 1] == '%') {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < format.size() && std::isdigit(static_cast<unsigned char>(format[j]))) ++j;
    if (j >= format.size() || (format[j] != 'd' && format[j] != 'i' && format[j] != 'u') || j - i > 4) {
      return std::nullopt;
    }
    kind = format[j];
    ++conversions;
    i = j;
  }
  if (conversions != 1 || index < INT32_MIN || index > INT32_MAX) return std::nullopt;
  char name[4096];
  const int n = kind == 'u' ? std::snprintf(name, sizeof name, format.c_str(), static_cast<unsigned>(index))
                            : std::snprintf(name, sizeof name, format.c_str(), static_cast<int>(index));
  if (n < 0 || static_cast<std::size_t>(n) >= sizeof name) return std::nullopt;
  return std::string(name);
}

// Reads the header (at most kMaxHeaderBytes and kMaxHeaderLines) and checks
// that the data files can hold the array it describes; only then may Teem
// allocate it.
Result<HeaderFacts> check_header(const std::string& path) {
  const auto fail = [&](const std::string& what) { return make_error("NRRD '" + path + "': " + what); };
  auto size = detail::file_size(path);  // "cannot open" / directory messages
  if (!size) return size.error();
  const std::size_t length = static_cast<std::size_t>(std::min<std::uint64_t>(*size, kMaxHeaderBytes));
  std::string text(length, '\0');
  if (auto read = detail::read_exact(path, 0, text.data(), length); !read) return read.error();
  if (text.rfind("NRRD000", 0) != 0 || text.size() < 8 || !std::isdigit(static_cast<unsigned char>(text[7]))) {
    return fail("not a NRRD file (it does not start with NRRD000X)");
  }

  std::map<std::string, std::string> fields;  // lower-case field name -> value
  std::vector<std::string> list_files;        // "data file: LIST" names
  bool in_list = false;
  std::optional<std::uint64_t> header_end;    // offset of attached data
  std::size_t pos = text.find('\n');
  if (pos == std::string::npos) return fail("header has no line end");
  ++pos;
  std::size_t lines = 1;
  while (pos < text.size()) {
    const std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos && length < *size) {
      return fail("header longer than " + std::to_string(kMaxHeaderBytes) + " bytes");
    }
    const std::size_t next = eol == std::string::npos ? text.size() : eol + 1;
    std::string line = text.substr(pos, next - pos);
    pos = next;
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    if (in_list) {
      if (line.empty()) break;
      if (list_files.size() >= kMaxDataFiles) return fail("more than " + std::to_string(kMaxDataFiles) + " data files");
      list_files.push_back(line);
      continue;
    }
    if (++lines > kMaxHeaderLines) {
      return fail("header has more than " + std::to_string(kMaxHeaderLines) + " lines");
    }
    if (line.empty()) {
      header_end = pos;
      break;
    }
    if (line[0] == '#' || line.find(":=") != std::string::npos) continue;  // comments, key/value pairs
    const auto colon = line.find(": ");
    if (colon == std::string::npos) continue;  // Teem reports malformed lines itself
    std::string name = lower(line.substr(0, colon));
    const std::string value = line.substr(colon + 2);
    if (name == "datafile") name = "data file";
    if (name == "byteskip") name = "byte skip";
    if (name == "lineskip") name = "line skip";
    fields[name] = value;
    if (name == "data file" && lower(split_words(value).empty() ? "" : split_words(value)[0]) == "list") in_list = true;
  }
  const auto field = [&](const char* name) -> const std::string* {
    const auto it = fields.find(name);
    return it == fields.end() ? nullptr : &it->second;
  };
  for (const char* required : {"dimension", "sizes", "type", "encoding"}) {
    if (!field(required)) return fail(std::string("header has no \"") + required + "\" field");
  }

  HeaderFacts facts;
  const auto dim = whole_number(*field("dimension"));
  if (!dim || *dim < 1 || *dim > NRRD_DIM_MAX) return fail("dimension '" + *field("dimension") + "' is not 1..16");
  const auto size_words = split_words(*field("sizes"));
  if (size_words.size() != static_cast<std::size_t>(*dim)) {
    return fail("sizes '" + *field("sizes") + "' do not give " + std::to_string(*dim) + " axis sizes");
  }
  for (const auto& w : size_words) {
    const auto v = whole_number(w);
    if (!v || *v < 1) return fail("sizes: '" + w + "' is not a whole number >= 1");
    facts.sizes.push_back(static_cast<std::uint64_t>(*v));
  }
  // Only 3-D scalar volumes (or 1 x W x H x D) are used; say so before reading anything.
  const bool leading_unit = *dim == 4 && facts.sizes[0] == 1;
  if (*dim != 3 && !leading_unit) {
    return fail("dimension " + std::to_string(*dim) + " is not supported (need a 3-D scalar volume)");
  }
  for (std::size_t a = leading_unit ? 1 : 0; a < facts.sizes.size(); ++a) {
    if (facts.sizes[a] > 0xffffffffu) return fail("axis size " + std::to_string(facts.sizes[a]) + " is out of range");
  }

  const int type = airEnumVal(nrrdType, field("type")->c_str());
  switch (type) {
    case nrrdTypeUChar: case nrrdTypeChar: case nrrdTypeUShort: case nrrdTypeShort:
    case nrrdTypeInt: case nrrdTypeUInt: case nrrdTypeFloat: case nrrdTypeDouble:
      break;
    default:
      return fail(std::string(type == nrrdTypeUnknown ? "unknown" : "unsupported") + " type '" + *field("type") +
                  "' (supported: uchar, signed char, ushort, short, int, uint, float, double)");
  }
  std::uint64_t bytes = nrrdTypeSize[type];
  for (const auto s : facts.sizes) {
    const auto product = detail::checked_mul(bytes, s);
    if (!product || *product > (std::uint64_t{1} << 62)) {
      return fail("sizes '" + *field("sizes") + "' overflow the byte count");
    }
    bytes = *product;
  }
  const std::uint64_t needed = bytes;
  if (auto s = check_volume_bytes(needed, path); !s) return s.error();

  const int encoding = airEnumVal(nrrdEncodingType, field("encoding")->c_str());
  if (encoding == nrrdEncodingTypeUnknown) return fail("unknown encoding '" + *field("encoding") + "'");

  if (const std::string* spacings = field("spacings")) {
    facts.has_spacings = true;
    const auto words = split_words(*spacings);
    for (std::size_t a = leading_unit ? 1 : 0; a < words.size() && a < facts.sizes.size(); ++a) {
      double v = 0.0;
      const auto [end, ec] = std::from_chars(words[a].data(), words[a].data() + words[a].size(), v);
      if (ec != std::errc{} || end != words[a].data() + words[a].size() || !std::isfinite(v) || !(v > 0.0)) {
        return fail("spacings '" + *spacings + "': axis " + std::to_string(a) + " spacing '" + words[a] +
                    "' is not a finite number > 0");
      }
    }
  }

  // The data files and how many bytes they hold.
  std::int64_t byte_skip = 0;
  if (const std::string* skip = field("byte skip")) {
    const auto v = whole_number(*skip);
    if (!v || *v < -1) return fail("byte skip '" + *skip + "' is not -1 or a byte count");
    byte_skip = *v;
  }
  const std::filesystem::path here = std::filesystem::path(path).parent_path();
  const auto resolve = [&](const std::string& name) {
    const std::filesystem::path p(name);
    return p.is_absolute() ? name : (here / p).string();
  };
  std::vector<std::string> data_files;
  std::uint64_t attached = 0;
  if (const std::string* data_file = field("data file")) {
    const auto words = split_words(*data_file);
    if (words.empty()) return fail("data file is empty");
    if (lower(words[0]) == "list") {
      for (const auto& name : list_files) data_files.push_back(resolve(name));
    } else if (words.size() >= 4) {
      const auto lo = whole_number(words[1]), hi = whole_number(words[2]), step = whole_number(words[3]);
      if (!lo || !hi || !step || *step == 0 || (*hi - *lo) / *step < 0) {
        return fail("data file '" + *data_file + "': expected FORMAT MIN MAX STEP");
      }
      const std::int64_t count = (*hi - *lo) / *step + 1;
      if (count > static_cast<std::int64_t>(kMaxDataFiles)) {
        return fail("data file '" + *data_file + "' names more than " + std::to_string(kMaxDataFiles) + " files");
      }
      for (std::int64_t i = 0; i < count; ++i) {
        auto name = pattern_name(words[0], *lo + i * *step);
        if (!name) return fail("data file format '" + words[0] + "' must hold one %d-style conversion");
        data_files.push_back(resolve(*name));
      }
    } else if (words.size() == 1) {
      data_files.push_back(resolve(words[0]));
    } else {
      data_files.push_back(resolve(*data_file));  // a name with spaces
    }
    if (data_files.empty()) return fail("data file LIST names no files");
  } else {
    if (!header_end) return fail("no data: the header does not end with an empty line and names no data file");
    attached = *size - *header_end;
  }
  std::uint64_t available = attached;
  for (const auto& name : data_files) {
    auto s = detail::file_size(name);
    if (!s) return fail("data file: " + s.error().message);
    const std::uint64_t skip = byte_skip > 0 ? static_cast<std::uint64_t>(byte_skip) : 0;
    available += detail::bytes_after(*s, skip);  // <= 65536 files of < 2^63 bytes: no wrap
  }
  if (byte_skip > 0 && data_files.empty()) available = detail::bytes_after(attached, static_cast<std::uint64_t>(byte_skip));

  const std::string what = "sizes " + *field("sizes") + " of " + *field("type") + " need " +
                           std::to_string(needed) + " bytes";
  switch (encoding) {
    case nrrdEncodingTypeRaw:
      if (available < needed) {
        return fail("data truncated: " + what + ", the data holds " + std::to_string(available));
      }
      break;
    case nrrdEncodingTypeAscii:  // at least one character per value
      if (available < needed / nrrdTypeSize[type]) {
        return fail("data truncated: " + what + " as text, the data has only " + std::to_string(available) +
                    " characters");
      }
      break;
    case nrrdEncodingTypeHex:  // two digits per byte
      if (available / 2 < needed) {
        return fail("data truncated: " + what + " as hex, the data has only " + std::to_string(available) +
                    " characters");
      }
      break;
    default:  // gzip, bzip2, zrl
      if (needed / kMaxExpansion > available) {
        return fail(what + ", more than " + std::to_string(kMaxExpansion) + " times the " +
                    std::to_string(available) + " compressed bytes there are");
      }
      break;
  }
  return facts;
}

}  // namespace

Result<Volume> load_nrrd(const std::string& path) {
  auto facts = check_header(path);
  if (!facts) return facts.error();

  std::unique_ptr<Nrrd, NrrdNuker> nrrd;
  {
    std::lock_guard lock(teem_mutex());
    nrrd.reset(nrrdNew());
    if (nrrdLoad(nrrd.get(), path.c_str(), nullptr) != 0) {
      return make_error("cannot load NRRD '" + path + "': " + take_biff_message());
    }
  }
  return volume_from_nrrd(*nrrd, path, *facts);
}

}  // namespace voltune
