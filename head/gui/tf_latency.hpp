#pragma once
// How long a transfer-function edit takes to reach the wall: each edit sent
// is remembered with the last wall frame done at that moment; the first wall
// frame all of whose nodes' records name it ends its wait (docs/gui.md,
// "Transfer-function editor"). Edits sent before it are superseded.
#include <chrono>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/metric_record.hpp"

namespace voltune {

class TfLatency {
 public:
  using Clock = std::chrono::steady_clock;

  void sent(const std::string& name, Clock::time_point at, std::uint64_t last_done_frame);
  // The records of wall frame `frame` (all nodes' or fewer); once per frame.
  void frame_records(std::uint64_t frame, const std::vector<MetricRecord>& records, std::size_t nodes,
                     Clock::time_point now);
  // Whether frame_records(frame, ...) could end a wait (so the caller
  // gathers the records once per new frame, and only while edits wait).
  bool wants(std::uint64_t frame) const { return !in_flight_.empty() && frame != checked_frame_; }
  // The `tf_edits` section of the GUI's --stats.
  nlohmann::json stats(const std::string& final_name) const;

 private:
  struct InFlight {
    std::string name;
    Clock::time_point sent;
    std::uint64_t last_done_frame = 0;  // the last wall frame done when it was sent
  };
  std::deque<InFlight> in_flight_;
  std::uint64_t checked_frame_ = 0;
  std::vector<double> ms_, frames_;
  std::size_t superseded_ = 0;
};

}  // namespace voltune
