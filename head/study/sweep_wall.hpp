#pragma once
// Measuring settings on the wall for sweeps and the tuner: makes a view
// current (camera, and the first time its reference is captured by every
// daemon), renders N frames of some parameters through the frame lock, waits
// for every record and turns them into wall frames (head/sweep_data.hpp).
//
// It drives a WallSession it does not own: the session's record sink must
// hand every record to on_record() (the sweep and tune commands do; the GUI
// does the same while it tunes). Not thread-safe: call it from the thread
// that owns the session.
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "common/camera.hpp"
#include "common/metric_record.hpp"
#include "common/render_params.hpp"
#include "common/result.hpp"
#include "common/transfer_function.hpp"
#include "head/study/sweep_data.hpp"
#include "head/wall/session.hpp"

namespace voltune::sweep {

struct WallScene {
  std::string volume;
  TransferFunction transfer_function;
  RenderParams reference_params;
  std::vector<std::string> view_names;
  std::vector<Camera> cameras;  // one per view
};

class WallMeasurer {
 public:
  WallMeasurer(WallSession& session, WallScene scene);

  // Every record of the session (the sink's job).
  void on_record(const MetricRecord& record);

  // Renders `frames` frames of `params` at view `view`; every node must take
  // part in every frame and send its record. `per_frame` is called after each
  // frame's lock (for progress bars). An Error names the node lost, the
  // records missing or the reference that failed.
  Result<std::vector<FrameSample>> measure(std::size_t view, const RenderParams& params, std::uint32_t frames,
                                           const std::function<void()>& per_frame = {});

  std::uint64_t frames_rendered() const { return frames_rendered_; }
  const WallScene& scene() const { return scene_; }
  std::chrono::milliseconds record_timeout{30'000};

 private:
  WallSession& session_;
  WallScene scene_;
  std::vector<bool> captured_;  // per view: reference captured in this session
  std::optional<std::size_t> current_view_;
  std::map<std::uint64_t, std::vector<MetricRecord>> pending_;  // frame id -> records of the frames we wait for
  std::uint64_t first_wanted_ = 0;
  std::uint64_t frames_rendered_ = 0;
};

}  // namespace voltune::sweep
