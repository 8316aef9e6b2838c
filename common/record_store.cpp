#include "common/record_store.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "common/atomic_file.hpp"

namespace voltune {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

Error io_error(const std::string& path, const std::string& doing, int err = errno) {
  return make_error(path + ": " + doing + ": " + std::strerror(err));
}

Status create_parent(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) return ok_status();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) return make_error(path + ": cannot create folder " + parent.string() + ": " + ec.message());
  return ok_status();
}

// If the file ends in a partial line (a crash mid-write), end it, so the next
// record starts on a line of its own. Not seekable (a pipe): nothing to do.
Status end_partial_line(std::FILE* f, const std::string& path) {
  if (std::fseek(f, 0, SEEK_END) != 0) {
    return errno == ESPIPE ? ok_status() : Status(io_error(path, "cannot seek"));
  }
  const long size = std::ftell(f);
  if (size < 0) return io_error(path, "cannot tell the size");
  if (size == 0) return ok_status();
  if (std::fseek(f, -1, SEEK_END) != 0) return io_error(path, "cannot seek");
  const int last = std::fgetc(f);
  if (last == EOF) return io_error(path, "cannot read the last byte");
  // A stream switching from reading to writing must seek in between.
  if (std::fseek(f, 0, SEEK_END) != 0) return io_error(path, "cannot seek");
  if (last != '\n' && (std::fputc('\n', f) == EOF || std::fflush(f) != 0)) {
    return io_error(path, "cannot end the partial last line");
  }
  return ok_status();
}

// nlohmann's parse error message, for the report of a skipped line: parsing
// again with a SAX handler that builds nothing and keeps only the error.
struct ParseErrorSax : nlohmann::json_sax<json> {
  std::string message = "not valid JSON";
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return true; }
  bool key(string_t&) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& ex) override {
    std::string what = ex.what();  // "[json.exception.parse_error.101] parse error at line 1, column 7: ..."
    if (const auto end = what.find("] "); end != std::string::npos) what.erase(0, end + 2);
    if (const auto at = what.find("line 1, column "); at != std::string::npos) what.erase(at, 8);
    message = "not valid JSON: " + what;
    return false;
  }
};

std::string json_parse_error(const std::string& line) {
  ParseErrorSax sax;
  (void)json::sax_parse(line, &sax);
  return sax.message;
}

// ---------------------------------------------------------------------------
// CSV: each column is a JSON pointer into to_json(record), so the flattening
// follows the JSON layout by construction. A column without a pointer takes
// "/" + its name with '.' as '/'.

struct Column {
  std::string name;
  std::string pointer;  // "" = "/" + name with '.' as '/'
};

// clang-format off
const Column kBeforeParams[] = {
    {"record_version"}, {"node"}, {"frame_id"}, {"start_ns"}, {"end_ns"}, {"gpu_start_ns"}, {"gpu_end_ns"},
    {"device"}, {"subgroup_size"}, {"variant"}, {"variant_notes"}, {"volume"}, {"transfer_function"},
    {"camera.eye.x", "/camera/eye/0"}, {"camera.eye.y", "/camera/eye/1"}, {"camera.eye.z", "/camera/eye/2"},
    {"camera.forward.x", "/camera/forward/0"}, {"camera.forward.y", "/camera/forward/1"},
    {"camera.forward.z", "/camera/forward/2"},
    {"camera.up.x", "/camera/up/0"}, {"camera.up.y", "/camera/up/1"}, {"camera.up.z", "/camera/up/2"},
    {"camera.fovy"},
    {"wall.width", "/wall/0"}, {"wall.height", "/wall/1"},
    {"tile.x", "/tile/0"}, {"tile.y", "/tile/1"}, {"tile.width", "/tile/2"}, {"tile.height", "/tile/3"},
    {"lowres.grid_width", "/lowres/grid/0"}, {"lowres.grid_height", "/lowres/grid/1"},
    {"lowres.origin_x", "/lowres/origin/0"}, {"lowres.origin_y", "/lowres/origin/1"},
    {"lowres.width", "/lowres/size/0"}, {"lowres.height", "/lowres/size/1"},
};
const Column kAfterParams[] = {
    {"time_ms"}, {"upscale_ms"}, {"frame_ms"},
    {"breakdown.upload_ms"}, {"breakdown.gpu_ms"}, {"breakdown.readback_ms"}, {"breakdown.quality_ms"},
    {"breakdown.blend_ms"}, {"breakdown.present_ms"},
    {"util"}, {"util_source"},
    {"rays"}, {"samples"}, {"non_empty"}, {"ert_rays"}, {"ert_percent"}, {"td"}, {"iterations"},
    {"psnr"}, {"mssim"}, {"ssim"}, {"mssim_scales"}, {"reference"}, {"reference_ms"},
    {"frames"}, {"frame_ms_min"}, {"frame_ms_max"}, {"time_ms_min"}, {"time_ms_max"},
};
// clang-format on

// The parameters' columns as version 1 wrote them (a frozen format); the
// table's later rows go at the end of the line, in table order, so readers
// that count columns keep finding every v1 column where it was.
constexpr std::string_view kV1ParamOrder[] = {
    "sampleDist", "imageFactor", "ert",        "ertThreshold",     "ess",              "essFactor",
    "adaptive",   "essGrid",     "gradients",  "shading",          "background",       "lighting.ambient",
    "lighting.diffuse", "lighting.specular", "lighting.shininess"};

void add_param_columns(const ParamRow& row, std::vector<Column>& out) {
  std::string path(row.key);
  std::replace(path.begin(), path.end(), '.', '/');
  if (row.kind == ParamKind::Colour) {
    for (int c = 0; c < 3; ++c) {
      out.push_back({"params." + std::string(row.key) + "." + "rgb"[c], "/params/" + path + "/" + std::to_string(c)});
    }
  } else {
    out.push_back({"params." + std::string(row.key), ""});
  }
}

const std::vector<Column>& columns() {
  static const std::vector<Column> all = [] {
    std::vector<Column> out(std::begin(kBeforeParams), std::end(kBeforeParams));
    for (const auto key : kV1ParamOrder) add_param_columns(*find_param(key), out);
    out.insert(out.end(), std::begin(kAfterParams), std::end(kAfterParams));
    // Later parameters and fields in the order they were added: the
    // parameters that predate predicted_ms, predicted_ms, refine_pass(es), then any parameter
    // the table gained after it, then the reference's TF fields.
    constexpr std::string_view kBeforePredicted[] = {"opacityTable", "preintegrated"};
    const auto listed = [](const auto& list, std::string_view key) {
      return std::find(std::begin(list), std::end(list), key) != std::end(list);
    };
    for (const auto key : kBeforePredicted) add_param_columns(*find_param(key), out);
    out.push_back({"predicted_ms", ""});
    out.push_back({"refine_pass", ""});
    out.push_back({"refine_passes", ""});
    for (const auto& row : render_param_table()) {
      if (!listed(kV1ParamOrder, row.key) && !listed(kBeforePredicted, row.key)) add_param_columns(row, out);
    }
    // Which TF the frame and its reference were rendered with, and whether
    // the reference is still being rendered (added after every parameter so far).
    out.push_back({"tf_fingerprint", ""});
    out.push_back({"reference_tf", ""});
    out.push_back({"reference_pending", ""});
    return out;
  }();
  return all;
}

const std::vector<json::json_pointer>& column_pointers() {
  static const std::vector<json::json_pointer> pointers = [] {
    std::vector<json::json_pointer> out;
    for (const Column& c : columns()) {
      std::string p = c.pointer;
      if (p.empty()) {
        p.append("/").append(c.name);
        std::replace(p.begin(), p.end(), '.', '/');
      }
      out.emplace_back(p);
    }
    return out;
  }();
  return pointers;
}

// RFC 4180: quote a cell holding a comma, quote or line break; double its quotes.
std::string csv_quoted(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

// Shortest text that reads back to the same double; integral values keep a
// ".0" so pandas gives the column a float type.
std::string csv_double(double d) {
  if (std::isnan(d)) return "";
  if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, d);
  std::string s(buf, ec == std::errc() ? end : buf);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string csv_cell(const json& v) {
  switch (v.type()) {
    case json::value_t::null: return "";
    case json::value_t::boolean: return v.get<bool>() ? "true" : "false";
    case json::value_t::number_unsigned: return std::to_string(v.get<std::uint64_t>());
    case json::value_t::number_integer: return std::to_string(v.get<std::int64_t>());
    case json::value_t::number_float: return csv_double(v.get<double>());
    case json::value_t::string: return csv_quoted(v.get_ref<const std::string&>());
    case json::value_t::array: {  // variant_notes: strings joined by "; "
      std::string joined;
      for (const json& e : v) {
        if (!joined.empty()) joined += "; ";
        joined += e.is_string() ? e.get_ref<const std::string&>() : e.dump();
      }
      return csv_quoted(joined);
    }
    default: return csv_quoted(v.dump());
  }
}

std::string csv_row(const json& record) {
  const auto& pointers = column_pointers();
  std::string row;
  for (std::size_t i = 0; i < pointers.size(); ++i) {
    if (i > 0) row += ',';
    if (record.contains(pointers[i])) row += csv_cell(record.at(pointers[i]));
  }
  return row + '\n';
}

std::string csv_header() {
  std::string header;
  for (const std::string& name : csv_columns()) header += (header.empty() ? "" : ",") + name;
  return header + '\n';
}

}  // namespace

Result<RecordWriter> RecordWriter::open(const std::string& path) {
  if (Status s = create_parent(path); !s.ok()) return s.error();
  std::FILE* f = std::fopen(path.c_str(), "ab+");
  if (!f) return io_error(path, "cannot open for appending");
  // Unbuffered: each line is one write(), so a failed one leaves nothing
  // queued in the FILE to come out later as half a line.
  std::setvbuf(f, nullptr, _IONBF, 0);
  RecordWriter writer;
  writer.file_.reset(f);
  writer.path_ = path;
  if (Status s = end_partial_line(f, path); !s.ok()) return s.error();
  return writer;
}

Status RecordWriter::append(const MetricRecord& record) { return append_json(to_json(record)); }

Status RecordWriter::append_json(const json& record) {
  if (!file_) return make_error(path_ + ": the record writer is not open");
  // One line (dump without indentation escapes newlines in strings); invalid
  // UTF-8 is replaced rather than thrown on. One fwrite, then flushed.
  std::string line = record.dump(-1, ' ', false, json::error_handler_t::replace);
  line += '\n';
  std::FILE* f = file_.get();
  const off_t before = ::lseek(fileno(f), 0, SEEK_END);
  if (std::fwrite(line.data(), 1, line.size(), f) != line.size() || std::fflush(f) != 0) {
    const int err = errno;
    // Only whole lines: what part of this one reached the file goes again.
    std::clearerr(f);
    if (before >= 0 && ::ftruncate(fileno(f), before) == 0) (void)std::fseek(f, 0, SEEK_END);
    return make_error(path_ + ": cannot append a record: " + std::strerror(err) + free_space_note(path_));
  }
  return ok_status();
}

void remove_if_empty(const std::string& path) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec) && fs::file_size(path, ec) == 0 && !ec) fs::remove(path, ec);
}

Result<ReadRecords> read_records(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return io_error(path, "cannot open the records");
  ReadRecords out;
  std::string line;  // std::getline grows it to any length
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const std::string where = path + ":" + std::to_string(number);
    const json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) {
      out.skipped.push_back(where + ": " + json_parse_error(line));
      continue;
    }
    auto record = metric_record_from_json(j, where);
    if (!record.ok()) {
      out.skipped.push_back(record.error().message);
      continue;
    }
    out.records.push_back(std::move(record).value());
  }
  if (in.bad()) return io_error(path, "cannot read the records");
  return out;
}

std::vector<std::string> csv_columns() {
  std::vector<std::string> names;
  for (const Column& c : columns()) names.emplace_back(c.name);
  return names;
}

Status write_csv(const std::string& path, const std::vector<MetricRecord>& records) {
  if (Status s = create_parent(path); !s.ok()) return s.error();
  // Written beside the target and renamed: a reader never sees half a table.
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) return io_error(tmp, "cannot create the CSV");
  bool ok = std::fputs(csv_header().c_str(), f) >= 0;
  for (std::size_t i = 0; ok && i < records.size(); ++i) ok = std::fputs(csv_row(to_json(records[i])).c_str(), f) >= 0;
  int err = errno;
  if (std::fclose(f) != 0 && ok) {
    ok = false;
    err = errno;
  }
  if (!ok) {
    std::remove(tmp.c_str());
    return io_error(tmp, "cannot write the CSV", err);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    err = errno;
    std::remove(tmp.c_str());
    return io_error(path, "cannot rename " + tmp + " to it", err);
  }
  return ok_status();
}

}  // namespace voltune
