#pragma once
// Strict reading of JSON objects for configs and protocol messages. A
// JsonReader reads the keys of one object into typed values and keeps the
// first failure (later reads return defaults and change nothing), so a parser
// is a flat list of reads followed by one check, not a ladder of early
// returns. Every error names the full path of the field ("wall.json: nodes[2].tile")
// and what was wrong with it.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <initializer_list>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/result.hpp"

namespace voltune {

class JsonReader {
 public:
  using Keys = std::span<const std::string_view>;
  // As `allowed`: every key passes (formats that stay readable when a later
  // minor version adds keys, such as metric records).
  static constexpr std::string_view kAnyKey[] = {"*"};

  // Reads the object `j` from `source` (a file, a socket; errors read
  // "source: field.path: what is wrong"); keys outside `allowed` are an error
  // (so a typo never passes silently). `j` that is not an object is an error
  // too, and then every read returns its default.
  JsonReader(const nlohmann::json& j, std::string source, Keys allowed);
  JsonReader(const nlohmann::json& j, std::string source, std::initializer_list<std::string_view> allowed)
      : JsonReader(j, std::move(source), Keys(allowed.begin(), allowed.size())) {}
  // The same, with field paths starting at `root_path` ("steps[2].params").
  JsonReader(const nlohmann::json& j, std::string source, std::string root_path, Keys allowed);

  // A nested object sharing this reader's first error. A missing key is an
  // error unless `optional`, in which case the nested reader reads nothing and
  // every *_or read returns its default.
  JsonReader object(std::string_view key, Keys allowed, bool optional = false);
  JsonReader object(std::string_view key, std::initializer_list<std::string_view> allowed,
                    bool optional = false) {
    return object(key, Keys(allowed.begin(), allowed.size()), optional);
  }

  // Another object (an array element), named `field_path`, sharing this
  // reader's first error.
  JsonReader nested(const nlohmann::json& j, std::string field_path, Keys allowed);
  JsonReader nested(const nlohmann::json& j, std::string field_path,
                    std::initializer_list<std::string_view> allowed) {
    return nested(j, std::move(field_path), Keys(allowed.begin(), allowed.size()));
  }

  bool has(std::string_view key) const;
  // The field path of `key` inside this object ("nodes[2].tile"); of the
  // object itself for an empty key.
  std::string path(std::string_view key) const;

  // Required fields. Integers must be integral JSON numbers (3.0 is refused)
  // within [lo, hi]; numbers must be finite and within [lo, hi].
  std::uint64_t uint(std::string_view key, std::uint64_t lo, std::uint64_t hi);
  std::int64_t integer(std::string_view key, std::int64_t lo, std::int64_t hi);
  double number(std::string_view key, double lo, double hi);
  bool boolean(std::string_view key);
  // A string of min_len..max_len bytes.
  std::string string(std::string_view key, std::size_t min_len, std::size_t max_len);
  // A value of the given type (object, array, string or boolean; numbers have
  // their own readers), or null when failed.
  const nlohmann::json* value(std::string_view key, nlohmann::json::value_t type);
  // Any value, or null when missing (then failed).
  const nlohmann::json* any(std::string_view key);

  // The number forms of files that carry measurements (metric records): a
  // number, "inf" or "-inf"; null reads as NaN here (how a NaN is written)
  // and as absent in the optional readers. No range: a record says what it measured.
  double measured(std::string_view key);
  std::optional<double> measured_or_null(std::string_view key);
  // An integer of T's range, or null (absent).
  template <class T>
  std::optional<T> integer_or_null(std::string_view key) {
    const nlohmann::json* v = any(key);
    if (!v || v->is_null()) return std::nullopt;
    return static_cast<T>(integer_at(*v, path(key), static_cast<std::int64_t>(std::numeric_limits<T>::min()),
                                     std::numeric_limits<T>::max()));
  }
  std::optional<std::uint64_t> uint_or_null(std::string_view key);
  std::vector<std::string> strings(std::string_view key);
  // [a, b, ...] of numbers, exactly `count` of them, each as measured().
  std::vector<double> measured_array(std::string_view key, std::size_t count);

  // Optional fields with defaults.
  std::uint64_t uint_or(std::string_view key, std::uint64_t fallback, std::uint64_t lo, std::uint64_t hi);
  std::int64_t integer_or(std::string_view key, std::int64_t fallback, std::int64_t lo, std::int64_t hi);

  // Element readers for arrays, with the element's own field path.
  std::uint64_t uint_at(const nlohmann::json& v, const std::string& at, std::uint64_t lo, std::uint64_t hi);
  double number_at(const nlohmann::json& v, const std::string& at, double lo, double hi);
  // An integer within [lo, hi] (hi as unsigned, so the whole uint64 range fits).
  std::int64_t integer_at(const nlohmann::json& v, const std::string& at, std::int64_t lo, std::uint64_t hi);

  // Records `message` about field path `at` unless an error is already recorded.
  void fail(const std::string& at, const std::string& message);
  bool ok() const { return !shared_->error.has_value(); }
  // The first error (only when !ok()).
  Error error() const { return make_error(*shared_->error); }
  Status status() const { return ok() ? ok_status() : Status(error()); }

 private:
  struct Shared {
    std::string source;
    std::optional<std::string> error;
  };
  JsonReader(const nlohmann::json* j, std::string field_path, std::shared_ptr<Shared> shared, Keys allowed);
  const nlohmann::json* find(std::string_view key);  // fails when missing

  double measured_at(const nlohmann::json& v, const std::string& at);

  const nlohmann::json* j_;  // null: nothing to read (missing optional object)
  std::string path_;         // field path of this object, "" at the root
  std::shared_ptr<Shared> shared_;
};

// "unknown key (did you mean 'camera'? known: name, camera)": what an
// unknown key gets, with the nearest known key when one is near.
std::string unknown_key_message(std::string_view key, std::span<const std::string_view> known);
// The first key of object `j` outside `allowed` as an Error "WHAT.KEY: ...".
Status check_known_keys(const nlohmann::json& j, std::initializer_list<std::string_view> allowed,
                        const std::string& what);

// "12" for a JSON value, short enough for an error message. Safe on values
// nested arbitrarily deep (it stops after the first few characters).
std::string json_excerpt(const nlohmann::json& v);

// Limits for JSON documents read from files (configs, scripts, sidecars).
struct JsonLimits {
  std::size_t max_bytes = std::size_t{16} << 20;  // 16 MiB: far above any real config
  std::size_t max_depth = 64;                     // real files nest < 8 levels
};

// Parses a whole JSON document strictly: a syntax error, nesting deeper than
// limits.max_depth and a key given twice in one object are errors. Every
// message starts with `source` and gives the line: "wall.json: line 3:
// duplicate key 'nodes'". Never throws; the depth check runs before the
// document is built, so no deep value ever exists.
Result<nlohmann::json> parse_json_text(std::string_view text, const std::string& source,
                                       const JsonLimits& limits = {});

// Reads and parses a JSON file with parse_json_text. The path must name a
// regular file of at most limits.max_bytes: "x: is a directory, not a JSON
// file", "x: cannot open: No such file or directory".
Result<nlohmann::json> read_json_file(const std::string& path, const JsonLimits& limits = {});

// True when nothing exists at `path` (callers that also accept a preset name
// or an inline spec word their own message for that case).
bool path_missing(const std::string& path);

// What kind of voltune file a JSON value looks like, by its keys ("a wall
// file", "a session script", "a views file", "a transfer function", "a
// ParaView preset file"), or "" when none: a file of the wrong kind is then
// named as what it is, not by its first unknown key.
std::string json_file_kind(const nlohmann::json& j);

}  // namespace voltune
