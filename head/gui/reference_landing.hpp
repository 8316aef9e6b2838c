#pragma once
// How quality comes back on the plot after a TF edit: per node, the wall
// frames from its background reference landing (after the node's last frame
// whose record said reference_pending) to the first record with quality
// being on the plot; and any record whose quality is against another TF's
// reference than its own (the daemons never send one; counted to show it).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/metric_record.hpp"

namespace voltune {

class ReferenceLanding {
 public:
  // A record the plot has just taken; `last_done_frame` is the newest wall
  // frame done at that moment.
  void plotted(const MetricRecord& record, std::uint64_t last_done_frame);

  struct Landing {
    std::string node;
    std::uint64_t last_pending_frame = 0;   // the reference landed after this frame
    std::uint64_t first_quality_frame = 0;  // the first frame measured against it
    std::uint64_t plotted_at_frame = 0;     // the newest wall frame done when the plot took it
    std::uint64_t wall_frames() const { return plotted_at_frame - last_pending_frame; }
  };
  const std::vector<Landing>& landings() const { return landings_; }
  std::uint64_t pending_records() const { return pending_records_; }
  std::uint64_t quality_records() const { return quality_records_; }
  std::uint64_t foreign_reference_records() const { return foreign_; }  // quality against another TF's reference

  // The `reference_landings` section of the GUI's --stats.
  nlohmann::json stats() const;

 private:
  std::map<std::string, std::uint64_t> last_pending_;  // node -> frame, while its reference is pending
  std::vector<Landing> landings_;
  std::uint64_t pending_records_ = 0, quality_records_ = 0, foreign_ = 0;
};

}  // namespace voltune
