#pragma once
// A per-node cost model (issue 15, item 1): from a node's last frames' exact
// counters it fits, online, what one unit of work costs on that node, and
// predicts the time of a setting before it is rendered.
//
//   t ≈ a·iterations + b·non_empty + c·pixels + d      (a, b, c, d >= 0)
//
// a: per loop iteration (each takes one sample), b: per composited sample
// (TF opacity > 0: shading, blending), c: per low-resolution pixel (ray
// set-up, the bounding-box test, the write), d: fixed per frame (dispatch).
// t is the record's `time_ms` (the ray-casting kernel, what the sweep and the
// tuner call a node's time), `frame_ms` where a node has no GPU timestamps.
//
// The counts of a setting not yet rendered are predicted from the latest
// frame seen with the same toggles (every parameter but sampleDist and
// imageFactor), scaled as docs/study.md measured the work to scale:
// iterations and non_empty ∝ 1 / (sampleDist · imageFactor²), pixels exactly
// (the low-resolution grid of the node's tile at the new imageFactor). With
// no frame of those toggles yet, the latest frame of any toggles is scaled
// the same way (the toggle is assumed not to change the counts: wrong for
// ESS/ERT, right for shading and lighting) and the prediction says so. The
// scene (camera, transfer function) is assumed unchanged since that frame:
// after a camera or TF change the first frame is predicted from the last
// counts anyway (docs/study.md measures how wrong that is).
//
// Pure C++: no Vulkan, no ZeroMQ. Deterministic: the same records in the
// same order give the same predictions.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/camera.hpp"
#include "common/metric_record.hpp"
#include "common/render_params.hpp"
#include "common/result.hpp"

namespace voltune {

// The counted work of one frame on one node, as the model's features.
struct CostCounts {
  double iterations = 0.0;
  double non_empty = 0.0;
  double pixels = 0.0;  // low-resolution samples the node renders (lowres width × height)
};

struct CostCoefficients {
  double per_iteration_ms = 0.0;
  double per_non_empty_ms = 0.0;
  double per_pixel_ms = 0.0;
  double fixed_ms = 0.0;
  double predict(const CostCounts& c) const {
    return per_iteration_ms * c.iterations + per_non_empty_ms * c.non_empty + per_pixel_ms * c.pixels + fixed_ms;
  }
};

// One observation for the fit: the counts, the time, and how much it counts.
struct CostSample {
  CostCounts counts;
  double ms = 0.0;
  double weight = 1.0;
};

struct CostFit {
  CostCoefficients coefficients;
  int terms = 0;                // coefficients allowed to be non-zero in the chosen model
  double rms_relative = 0.0;    // weighted RMS of (pred - t) / t over the samples
  std::size_t samples = 0;
};

// Non-negative, relative (each row divided by its t) weighted least squares
// over the samples. Refuses an empty set, and any sample with a count that is
// negative or not finite, a time <= 0 or not finite, or a weight <= 0 (the
// message names the sample and why). See cost_model.cpp for the method.
Result<CostFit> fit_cost(std::span<const CostSample> samples);

// The time the model predicts, and where its counts came from.
struct CostPrediction {
  double ms = 0.0;
  CostCounts counts;
  // "same toggles" (scaled from the latest frame with these toggles) or
  // "other toggles" (no frame with them yet: scaled from the latest frame).
  std::string counts_from;
  std::size_t fit_samples = 0;  // frames in the fit used
};

struct CostModelOptions {
  std::size_t window = 32;            // frames kept per toggle state
  double forgetting = 0.9;            // weight of a frame k frames old: forgetting^k (follows drift)
  std::size_t min_fit_frames = 4;     // a toggle state's own fit needs this many frames, else all frames are used
  // After a first fit, frames whose relative residual exceeds this many
  // robust standard deviations (1.4826 x the median absolute residual) are
  // left out and the fit repeated once (0: off). See cost_model.cpp.
  double outlier_sigmas = 2.5;
};

// The counts and time of a record as the model reads them, or why it cannot
// use it (no counters, no time, no pixels, a time <= 0 or not finite).
Result<CostSample> cost_sample(const MetricRecord& record);
// The key of a setting's toggles: its parameters without sampleDist and imageFactor.
std::string cost_toggle_key(const RenderParams& params);

class CostModel {
 public:
  explicit CostModel(CostModelOptions options = {}) : options_(options) {}

  // Takes the record into the model; an error (with the reason) when it is
  // ignored: then the model is unchanged.
  Status observe(const MetricRecord& record);
  // The predicted time of rendering `params` on `view`; nullopt before the
  // first usable frame.
  std::optional<CostPrediction> predict(const RenderParams& params, const TileView& view) const;
  // The counts predicted for `params` on `view` from the latest frames.
  std::optional<CostCounts> predict_counts(const RenderParams& params, const TileView& view,
                                           std::string* from = nullptr) const;
  // The fit a prediction for `params` uses.
  std::optional<CostFit> fit_for(const RenderParams& params) const;

  std::size_t frames_observed() const { return observed_; }
  std::size_t frames_ignored() const { return ignored_; }

 private:
  struct Frame {
    CostSample sample;
    RenderParams params;
    std::uint64_t order = 0;
  };
  struct Toggles {
    std::deque<Frame> frames;  // newest last, at most options_.window
    std::optional<CostFit> fit;
  };
  std::optional<CostFit> fit_all() const;
  void refit(Toggles& t) const;
  std::optional<CostFit> robust_fit(std::vector<CostSample> samples) const;

  CostModelOptions options_;
  std::map<std::string, Toggles> toggles_;
  std::optional<Frame> latest_;
  std::uint64_t observed_ = 0, ignored_ = 0;
  std::optional<CostFit> all_fit_;  // over every toggle state's window
};

}  // namespace voltune
