#pragma once
// Records on disk: JSON Lines (one record a line, append-only, flushed after
// every record) and a CSV export with one column per field that pandas reads
// as-is. A truncated last line (a crash mid-write) does not make the rest
// unreadable.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "common/metric_record.hpp"
#include "common/result.hpp"

namespace voltune {

class RecordWriter {
 public:
  // Opens `path` for appending (creating parent folders). If the file ends in
  // a partial line, a newline is written first so the next record starts
  // clean (the partial line stays, and readers skip it).
  static Result<RecordWriter> open(const std::string& path);
  // Writes one line and flushes it to the OS. Fails (with the path) on I/O errors.
  Status append(const MetricRecord& record);
  Status append_json(const nlohmann::json& record);
  const std::string& path() const { return path_; }

 private:
  struct Closer { void operator()(std::FILE* f) const { if (f) std::fclose(f); } };
  std::unique_ptr<std::FILE, Closer> file_;
  std::string path_;
};

// Removes `path` if it is an empty file (a run that ended before its first
// record must not leave a file that makes the next run there need --overwrite).
void remove_if_empty(const std::string& path);

struct ReadRecords {
  std::vector<MetricRecord> records;
  std::vector<std::string> skipped;  // "FILE:LINE: why" for each line that did not parse
};
// Reads every complete, valid line; bad lines are skipped and reported, not fatal.
// Fails only when the file cannot be opened.
Result<ReadRecords> read_records(const std::string& path);

// CSV with a header row: one column per flattened field ("params.sampleDist",
// "tile.x", ...), in a fixed order; +inf as "inf", absent as an empty cell.
Status write_csv(const std::string& path, const std::vector<MetricRecord>& records);
std::vector<std::string> csv_columns();

}  // namespace voltune
