#include "head/gui/reference_landing.hpp"

#include <algorithm>
#include <cstdio>

namespace voltune {

void ReferenceLanding::plotted(const MetricRecord& r, std::uint64_t last_done_frame) {
  if (r.reference_pending) {
    ++pending_records_;
    auto& last = last_pending_[r.node];
    last = std::max(last, r.frame_id);
    return;
  }
  if (!r.psnr) return;
  ++quality_records_;
  if (!r.reference_tf.empty() && r.reference_tf != r.tf_fingerprint) ++foreign_;
  const auto it = last_pending_.find(r.node);
  if (it == last_pending_.end() || r.frame_id <= it->second) return;  // a late record of before the landing
  const Landing landing{r.node, it->second, r.frame_id, std::max(last_done_frame, r.frame_id)};
  landings_.push_back(landing);
  last_pending_.erase(it);
  std::fprintf(stderr,
               "[voltune-head gui] node %s: quality against its new reference (tf %s) from frame %llu, on the plot "
               "%llu wall frame(s) after the reference landed\n",
               r.node.c_str(), r.reference_tf.c_str(), static_cast<unsigned long long>(r.frame_id),
               static_cast<unsigned long long>(landing.wall_frames()));
}

nlohmann::json ReferenceLanding::stats() const {
  nlohmann::json list = nlohmann::json::array();
  std::uint64_t worst = 0;
  for (const auto& l : landings_) {
    list.push_back({{"node", l.node},
                    {"last_pending_frame", l.last_pending_frame},
                    {"first_quality_frame", l.first_quality_frame},
                    {"plotted_at_frame", l.plotted_at_frame},
                    {"wall_frames", l.wall_frames()}});
    worst = std::max(worst, l.wall_frames());
  }
  return {{"landings", list},
          {"max_wall_frames", worst},
          {"still_pending", last_pending_.size()},
          {"pending_records", pending_records_},
          {"quality_records", quality_records_},
          {"foreign_reference_records", foreign_}};
}

}  // namespace voltune
