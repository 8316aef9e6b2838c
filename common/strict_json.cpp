#include "common/strict_json.hpp"

#include "common/nearest_name.hpp"
#include "common/regular_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

namespace voltune {

using nlohmann::json;

namespace {

const char* type_name(json::value_t t) {
  switch (t) {
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    default: return "a number";
  }
}

std::optional<std::uint64_t> as_uint(const json& v) {
  if (v.is_number_unsigned()) return v.get<std::uint64_t>();
  if (v.is_number_integer() && v.get<std::int64_t>() >= 0) {
    return static_cast<std::uint64_t>(v.get<std::int64_t>());
  }
  return std::nullopt;
}

std::optional<std::int64_t> as_int(const json& v) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(INT64_MAX)) return std::nullopt;
    return static_cast<std::int64_t>(u);
  }
  if (v.is_number_integer()) return v.get<std::int64_t>();
  return std::nullopt;
}

template <class A, class B>
std::string range_text(A lo, B hi) {
  std::ostringstream s;
  s << "[" << lo << ", " << hi << "]";
  return s.str();
}

}  // namespace

namespace {

// Appends the compact text of `v` to `out` until `out` is longer than
// `limit`. Every level writes a bracket before it descends, so the recursion
// is at most `limit` deep however deep `v` is (a dump() of 10^5 nested arrays
// overflows the stack).
void excerpt_into(const json& v, std::string& out, std::size_t limit) {
  if (out.size() > limit) return;
  const auto scalar = [&](const json& s) { out += s.dump(-1, ' ', false, json::error_handler_t::replace); };
  if (v.is_object()) {
    out += '{';
    bool first = true;
    for (auto it = v.begin(); it != v.end() && out.size() <= limit; ++it) {
      if (!first) out += ',';
      first = false;
      scalar(json(it.key().substr(0, limit)));
      out += ':';
      excerpt_into(it.value(), out, limit);
    }
    out += '}';
  } else if (v.is_array()) {
    out += '[';
    bool first = true;
    for (auto it = v.begin(); it != v.end() && out.size() <= limit; ++it) {
      if (!first) out += ',';
      first = false;
      excerpt_into(*it, out, limit);
    }
    out += ']';
  } else if (v.is_string()) {
    scalar(json(v.get_ref<const std::string&>().substr(0, limit)));  // a prefix is enough
  } else {
    scalar(v);
  }
}

}  // namespace

std::string json_excerpt(const json& v) {
  std::string text;
  excerpt_into(v, text, 40);
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

namespace {

std::size_t line_at(std::string_view text, std::size_t pos) {
  pos = std::min(pos, text.size());
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
}

struct StructureProblems {
  std::optional<std::string> too_deep;   // reported before parsing
  std::optional<std::string> duplicate;  // reported only for valid JSON
};

// One pass over the text that follows brackets, strings and object keys (it
// does not validate: nlohmann's parser does that). It finds nesting deeper
// than max_depth before anything is built and the first key given twice in
// one object, with their lines, which nlohmann's parser does not report
// (it silently keeps the last value).
StructureProblems scan_structure(std::string_view text, std::size_t max_depth) {
  struct Frame {
    bool object = false;
    bool expect_key = false;
    std::set<std::string, std::less<>> keys;
  };
  StructureProblems found;
  std::vector<Frame> stack;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"') {
      const std::size_t begin = i + 1;
      std::size_t end = begin;
      while (end < text.size() && text[end] != '"') end += text[end] == '\\' ? 2 : 1;
      end = std::min(end, text.size());
      if (!stack.empty() && stack.back().object && stack.back().expect_key) {
        const std::string_view raw = text.substr(begin, end - begin);
        std::string key(raw);
        if (raw.find('\\') != std::string_view::npos) {  // compare decoded keys ("a" == "\u0061")
          const json decoded = json::parse("\"" + key + "\"", nullptr, false);
          if (decoded.is_string()) key = decoded.get<std::string>();
        }
        if (!stack.back().keys.insert(key).second && !found.duplicate) {
          const std::string shown = key.size() > 40 ? key.substr(0, 37) + "..." : key;
          found.duplicate = "line " + std::to_string(line_at(text, i)) + ": duplicate key '" + shown + "'";
        }
        stack.back().expect_key = false;
      }
      i = end;
    } else if (c == '{' || c == '[') {
      if (stack.size() >= max_depth) {
        found.too_deep = "line " + std::to_string(line_at(text, i)) + ": nested deeper than " +
                         std::to_string(max_depth) + " levels";
        return found;
      }
      stack.push_back(Frame{c == '{', c == '{', {}});
    } else if (c == '}' || c == ']') {
      if (!stack.empty()) stack.pop_back();
    } else if (c == ',') {
      if (!stack.empty() && stack.back().object) stack.back().expect_key = true;
    }
  }
  return found;
}

// "line 3, column 5: syntax error ..." from nlohmann's "[json.exception.
// parse_error.101] parse error at line 3, column 5: syntax error ...".
std::string parse_error_text(const json::exception& e) {
  std::string what = e.what();
  if (const auto bracket = what.find("] "); bracket != std::string::npos) what.erase(0, bracket + 2);
  for (const char* prefix : {"parse error at ", "parse error: "}) {
    if (what.rfind(prefix, 0) == 0) {
      what.erase(0, std::char_traits<char>::length(prefix));
      break;
    }
  }
  return what;
}

}  // namespace

Result<json> parse_json_text(std::string_view text, const std::string& source, const JsonLimits& limits) {
  const std::string at = source.empty() ? std::string() : source + ": ";
  if (text.size() > limits.max_bytes) {
    return make_error(at + std::to_string(text.size()) + " bytes is more than the " +
                      std::to_string(limits.max_bytes) + " a JSON document may have");
  }
  const StructureProblems problems = scan_structure(text, limits.max_depth);
  if (problems.too_deep) return make_error(at + *problems.too_deep);
  json j;
  try {
    j = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/true, /*ignore_comments=*/false);
  } catch (const json::exception& e) {
    return make_error(at + "not valid JSON: " + parse_error_text(e));
  } catch (const std::bad_alloc&) {
    return make_error(at + "out of memory while parsing JSON");
  }
  if (problems.duplicate) return make_error(at + *problems.duplicate);
  return j;
}

bool path_missing(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::status(path, ec).type() == std::filesystem::file_type::not_found) return true;
  // A name no file can have (FILE.json#<a long preset name>) is missing too.
  return ec == std::errc::filename_too_long || ec == std::errc::not_a_directory;
}

std::string json_file_kind(const json& j) {
  if (j.is_array() && !j.empty() && j[0].is_object() && (j[0].contains("RGBPoints") || j[0].contains("Points"))) {
    return "a ParaView preset file";
  }
  if (!j.is_object()) return {};
  if (j.contains("nodes") && j.contains("head")) return "a wall file";
  if (j.contains("steps")) return "a session script";
  if (j.contains("views") && j.contains("volume")) return "a views file";
  if (j.contains("points")) return "a transfer function";
  return {};
}

Result<json> read_json_file(const std::string& path, const JsonLimits& limits) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (status.type() == fs::file_type::not_found) {
    return make_error(path + ": cannot open: " + std::make_error_code(std::errc::no_such_file_or_directory).message());
  }
  if (ec) return make_error(path + ": cannot open: " + ec.message());
  if (fs::is_directory(status)) return make_error(path + ": is a directory, not a JSON file");
  if (!fs::is_regular_file(status)) return make_error(path + ": not a regular file, not a JSON file");
  const auto too_large = [&] {
    return make_error(path + ": more than " + std::to_string(limits.max_bytes) +
                      " bytes, too large for a JSON file");
  };
  const auto size = fs::file_size(path, ec);
  if (!ec && size > limits.max_bytes) return too_large();
  auto opened = open_regular_file(path);  // never blocks on a FIFO swapped in after the stat
  if (!opened) return make_error(path + ": " + opened.error().message);
  StdioFile file = std::move(opened).value();
  // Read at most one byte more than allowed: the size on disk may change
  // between stat and read, and a file that is too large is never read whole.
  std::string text;
  if (!ec) text.reserve(static_cast<std::size_t>(size) + 1);
  char buffer[65536];
  while (text.size() <= limits.max_bytes) {
    const std::size_t want = std::min(sizeof buffer, limits.max_bytes + 1 - text.size());
    const std::size_t got = std::fread(buffer, 1, want, file.get());
    text.append(buffer, got);
    if (got < want) break;
  }
  if (std::ferror(file.get())) return make_error(path + ": cannot read: " + std::strerror(errno));
  if (text.size() > limits.max_bytes) return too_large();
  return parse_json_text(text, path, limits);
}

JsonReader::JsonReader(const json& j, std::string source, Keys allowed)
    : JsonReader(&j, "", std::make_shared<Shared>(Shared{std::move(source), std::nullopt}), allowed) {}

std::string unknown_key_message(std::string_view key, std::span<const std::string_view> known) {
  const std::vector<std::string> names(known.begin(), known.end());
  std::string list;
  for (const auto& k : names) list += (list.empty() ? "" : ", ") + k;
  std::vector<std::string> parts;
  if (const auto near = nearest_name(key, names)) parts.push_back("did you mean '" + *near + "'?");
  if (!names.empty() && names.size() <= 24) parts.push_back("known: " + list);  // a long list helps nobody
  if (parts.empty()) return "unknown key";
  return "unknown key (" + (parts.size() == 2 ? parts[0] + " " + parts[1] : parts[0]) + ")";
}

Status check_known_keys(const json& j, std::initializer_list<std::string_view> allowed, const std::string& what) {
  const std::span<const std::string_view> known(allowed.begin(), allowed.size());
  for (const auto& [key, v] : j.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      return make_error(what + "." + key + ": " + unknown_key_message(key, known));
    }
  }
  return ok_status();
}

JsonReader::JsonReader(const json& j, std::string source, std::string root_path, Keys allowed)
    : JsonReader(&j, std::move(root_path), std::make_shared<Shared>(Shared{std::move(source), std::nullopt}),
                 allowed) {}

JsonReader::JsonReader(const json* j, std::string field_path, std::shared_ptr<Shared> shared, Keys allowed)
    : j_(j), path_(std::move(field_path)), shared_(std::move(shared)) {
  if (!j_) return;
  if (!j_->is_object()) {
    fail(path_, "must be a JSON object, got " + json_excerpt(*j_));
    j_ = nullptr;
    return;
  }
  if (allowed.size() == 1 && allowed[0] == kAnyKey[0]) return;
  for (const auto& [key, v] : j_->items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      fail(path(key), unknown_key_message(key, allowed));
      return;
    }
  }
}

JsonReader JsonReader::nested(const json& j, std::string field_path, Keys allowed) {
  return JsonReader(ok() ? &j : nullptr, std::move(field_path), shared_, allowed);
}

std::string JsonReader::path(std::string_view key) const {
  if (key.empty()) return path_;
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

bool JsonReader::has(std::string_view key) const { return j_ && j_->contains(key); }

void JsonReader::fail(const std::string& at, const std::string& message) {
  if (shared_->error) return;
  std::string text = shared_->source;
  if (!at.empty()) text += (text.empty() ? "" : ": ") + at;
  shared_->error = (text.empty() ? "" : text + ": ") + message;
}

const json* JsonReader::find(std::string_view key) {
  if (!ok() || !j_) return nullptr;
  const auto it = j_->find(key);
  if (it == j_->end()) {
    fail(path(key), "missing");
    return nullptr;
  }
  return &*it;
}

JsonReader JsonReader::object(std::string_view key, Keys allowed, bool optional) {
  const json* v = nullptr;
  if (ok() && j_ && (!optional || j_->contains(key))) v = find(key);
  return JsonReader(v, path(key), shared_, allowed);
}

std::uint64_t JsonReader::uint_at(const json& v, const std::string& at, std::uint64_t lo, std::uint64_t hi) {
  if (!ok()) return lo;
  const auto u = as_uint(v);
  if (!u) {
    fail(at, "must be a non-negative integer, got " + json_excerpt(v));
    return lo;
  }
  if (*u < lo || *u > hi) {
    fail(at, std::to_string(*u) + " is out of range " + range_text(lo, hi));
    return lo;
  }
  return *u;
}

double JsonReader::number_at(const json& v, const std::string& at, double lo, double hi) {
  if (!ok()) return lo;
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    fail(at, "must be a finite number, got " + json_excerpt(v));
    return lo;
  }
  const double d = v.get<double>();
  if (d < lo || d > hi) {
    fail(at, json_excerpt(v) + " is out of range " + range_text(lo, hi));
    return lo;
  }
  return d;
}

std::uint64_t JsonReader::uint(std::string_view key, std::uint64_t lo, std::uint64_t hi) {
  const json* v = find(key);
  return v ? uint_at(*v, path(key), lo, hi) : lo;
}

std::uint64_t JsonReader::uint_or(std::string_view key, std::uint64_t fallback, std::uint64_t lo,
                                  std::uint64_t hi) {
  return has(key) ? uint(key, lo, hi) : fallback;
}

std::int64_t JsonReader::integer(std::string_view key, std::int64_t lo, std::int64_t hi) {
  const json* v = find(key);
  if (!v) return lo;
  const auto i = as_int(*v);
  if (!i) {
    fail(path(key), "must be an integer, got " + json_excerpt(*v));
    return lo;
  }
  if (*i < lo || *i > hi) {
    fail(path(key), std::to_string(*i) + " is out of range " + range_text(lo, hi));
    return lo;
  }
  return *i;
}

std::int64_t JsonReader::integer_or(std::string_view key, std::int64_t fallback, std::int64_t lo,
                                    std::int64_t hi) {
  return has(key) ? integer(key, lo, hi) : fallback;
}

std::int64_t JsonReader::integer_at(const json& v, const std::string& at, std::int64_t lo, std::uint64_t hi) {
  if (!ok()) return lo;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if ((lo <= 0 || u >= static_cast<std::uint64_t>(lo)) && u <= hi) return static_cast<std::int64_t>(u);
    fail(at, std::to_string(u) + " is out of range " + range_text(lo, hi));
    return lo;
  }
  if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (i >= lo && (i < 0 || static_cast<std::uint64_t>(i) <= hi)) return i;
    fail(at, std::to_string(i) + " is out of range " + range_text(lo, hi));
    return lo;
  }
  fail(at, "must be an integer, got " + json_excerpt(v));
  return lo;
}

const json* JsonReader::any(std::string_view key) { return find(key); }

double JsonReader::measured_at(const json& v, const std::string& at) {
  if (!ok()) return 0.0;
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) {
    const auto& s = v.get_ref<const std::string&>();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
  }
  fail(at, "must be a number, \"inf\", \"-inf\" or null, got " + json_excerpt(v));
  return 0.0;
}

double JsonReader::measured(std::string_view key) {
  const json* v = find(key);
  return v ? measured_at(*v, path(key)) : 0.0;
}

std::optional<double> JsonReader::measured_or_null(std::string_view key) {
  const json* v = find(key);
  if (!v || v->is_null()) return std::nullopt;
  const double d = measured_at(*v, path(key));
  if (!ok()) return std::nullopt;
  return d;
}

std::optional<std::uint64_t> JsonReader::uint_or_null(std::string_view key) {
  const json* v = find(key);
  if (!v || v->is_null()) return std::nullopt;
  const std::uint64_t u = uint_at(*v, path(key), 0, std::numeric_limits<std::uint64_t>::max());
  if (!ok()) return std::nullopt;
  return u;
}

std::vector<std::string> JsonReader::strings(std::string_view key) {
  const json* a = value(key, json::value_t::array);
  std::vector<std::string> out;
  for (std::size_t i = 0; a && ok() && i < a->size(); ++i) {
    if (!(*a)[i].is_string()) fail(path(key) + "[" + std::to_string(i) + "]", "must be a string");
    else out.push_back((*a)[i].get<std::string>());
  }
  return out;
}

std::vector<double> JsonReader::measured_array(std::string_view key, std::size_t count) {
  const json* a = value(key, json::value_t::array);
  if (a && a->size() != count) fail(path(key), "must be an array of " + std::to_string(count) + " numbers");
  std::vector<double> out(count, 0.0);
  for (std::size_t i = 0; a && ok() && i < count; ++i) out[i] = measured_at((*a)[i], path(key) + "[" + std::to_string(i) + "]");
  return out;
}

double JsonReader::number(std::string_view key, double lo, double hi) {
  const json* v = find(key);
  return v ? number_at(*v, path(key), lo, hi) : lo;
}

bool JsonReader::boolean(std::string_view key) {
  const json* v = find(key);
  if (!v) return false;
  if (!v->is_boolean()) {
    fail(path(key), "must be true or false, got " + json_excerpt(*v));
    return false;
  }
  return v->get<bool>();
}

std::string JsonReader::string(std::string_view key, std::size_t min_len, std::size_t max_len) {
  const json* v = find(key);
  if (!v) return {};
  if (!v->is_string()) {
    fail(path(key), "must be a string, got " + json_excerpt(*v));
    return {};
  }
  std::string s = v->get<std::string>();
  if (s.size() < min_len || s.size() > max_len) {
    fail(path(key), min_len > 0 && s.empty()
                        ? std::string("must not be empty")
                        : "length " + std::to_string(s.size()) + " is out of range " +
                              range_text(min_len, max_len));
    return {};
  }
  return s;
}

const json* JsonReader::value(std::string_view key, json::value_t type) {
  const json* v = find(key);
  if (!v) return nullptr;
  if (v->type() != type) {
    fail(path(key), std::string("must be ") + type_name(type) + ", got " + json_excerpt(*v));
    return nullptr;
  }
  return v;
}

}  // namespace voltune
