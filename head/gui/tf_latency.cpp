#include "head/gui/tf_latency.hpp"

#include <algorithm>
#include <cstdio>
#include <optional>

#include "common/statistics.hpp"

namespace voltune {

void TfLatency::sent(const std::string& name, Clock::time_point at, std::uint64_t last_done_frame) {
  in_flight_.push_back({name, at, last_done_frame});
  while (in_flight_.size() > 512) in_flight_.pop_front();
}

void TfLatency::frame_records(std::uint64_t frame, const std::vector<MetricRecord>& records, std::size_t nodes,
                              Clock::time_point now) {
  if (in_flight_.empty() || frame == checked_frame_) return;
  checked_frame_ = frame;
  if (records.empty() || records.size() < nodes) return;
  const std::string& name = records.front().transfer_function;
  for (const auto& r : records) {
    if (r.transfer_function != name) return;
  }
  // The newest sent edit of that name (an undo may send a name again).
  std::optional<std::size_t> hit;
  for (std::size_t i = 0; i < in_flight_.size(); ++i) {
    if (in_flight_[i].name == name) hit = i;
  }
  if (!hit) return;
  const InFlight& e = in_flight_[*hit];
  const double ms = std::chrono::duration<double, std::milli>(now - e.sent).count();
  const double wall_frames = static_cast<double>(frame - e.last_done_frame);
  ms_.push_back(ms);
  frames_.push_back(wall_frames);
  superseded_ += *hit;
  std::fprintf(stderr,
               "[voltune-head gui] tf '%s' on every node's record of frame %llu: %.1f ms after the edit, "
               "%.0f wall frame(s) (%zu earlier edit(s) superseded)\n",
               name.c_str(), static_cast<unsigned long long>(frame), ms, wall_frames, *hit);
  in_flight_.erase(in_flight_.begin(), in_flight_.begin() + static_cast<std::ptrdiff_t>(*hit) + 1);
}

nlohmann::json TfLatency::stats(const std::string& final_name) const {
  nlohmann::json edits = {{"sent_and_seen", ms_.size()}, {"superseded", superseded_},
                          {"unseen", in_flight_.size()}, {"final_name", final_name}};
  const auto summary = [](const std::vector<double>& v) {
    return nlohmann::json{{"median", median(v)}, {"max", *std::max_element(v.begin(), v.end())}, {"all", v}};
  };
  if (!ms_.empty()) {
    edits["latency_ms"] = summary(ms_);
    edits["latency_wall_frames"] = summary(frames_);
  }
  return edits;
}

}  // namespace voltune
