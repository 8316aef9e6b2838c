#pragma once
// The metric record: one per frame and node, with the paper's Table 1 names
// (util, samples, non_empty, ert_percent, td, time_ms, psnr, mssim). Field by
// field in docs/metrics.md. Versioned: readers refuse a newer major version.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/camera.hpp"
#include "common/render_params.hpp"
#include "common/result.hpp"

namespace voltune {

inline constexpr int kMetricRecordVersion = 1;

// Where the time of a frame went on the node, in milliseconds.
struct FrameBreakdown {
  double upload_ms = 0.0;    // uniforms and any state uploads
  double gpu_ms = 0.0;       // submit until the fence signalled (includes the kernels)
  double readback_ms = 0.0;  // copying the tile and counters to host memory
  double quality_ms = 0.0;   // PSNR / MS-SSIM against the reference
  double blend_ms = 0.0;     // edge-blend ramps (wall)
  double present_ms = 0.0;   // window presentation (wall)
};

struct MetricRecord {
  // identity
  int record_version = kMetricRecordVersion;
  std::string node = "local";       // node id ("local" outside a wall)
  std::uint64_t frame_id = 0;
  std::int64_t start_ns = 0;        // CLOCK_MONOTONIC, frame start on the node
  std::int64_t end_ns = 0;          // CLOCK_MONOTONIC, frame end
  std::optional<std::int64_t> gpu_start_ns;  // ray-casting kernel on CLOCK_MONOTONIC
  std::optional<std::int64_t> gpu_end_ns;    // (VK_EXT_calibrated_timestamps; absent otherwise)

  // context
  std::string device;
  std::uint32_t subgroup_size = 0;
  std::string variant;                     // e.g. "shading+ert+ess+adaptive+counters"
  std::vector<std::string> variant_notes;  // effects the scene dropped, and why
  std::string volume;                      // spec or file name
  std::string transfer_function;
  Camera camera;
  TileView view;                           // wall size and this node's tile
  LowResGrid lowres;
  RenderParams params;

  // cost
  std::optional<double> time_ms;     // ray-casting kernel, GPU timestamps
  std::optional<double> upscale_ms;  // upscale pass, GPU timestamps
  double frame_ms = 0.0;             // whole frame on the node
  FrameBreakdown breakdown;
  std::optional<double> util;        // percent, see util_source
  std::string util_source = "none";  // "nvml", "cpu" or "none" (then util is absent)

  // counters (absent when the variant has none)
  std::optional<std::uint64_t> rays, samples, non_empty, ert_rays, td, iterations;
  std::optional<double> ert_percent;  // ert_rays / rays * 100 (0 when rays = 0)

  // quality against the reference of the same view (absent without one)
  std::optional<double> psnr;    // dB, +infinity for identical images
  std::optional<double> mssim;
  std::optional<double> ssim;    // single-scale, for reference
  std::optional<int> mssim_scales;  // 5, fewer for small images (weights renormalised), 0 = global SSIM
  std::string reference;         // what the quality was measured against (cache key or file)
  std::optional<double> reference_ms;  // time the reference render took
  // Which transfer function the frame and its reference were rendered with
  // (tf_fingerprint(), 16 hex digits): quality is only ever measured against a
  // reference of the frame's own TF, and these let a reader check that.
  std::string tf_fingerprint;    // the frame's TF (empty: written before the field existed)
  std::string reference_tf;      // the reference's TF (empty without quality)
  // The reference of this view is being rendered in the background (after a
  // TF edit): quality is absent until it lands, not missing for good.
  bool reference_pending = false;

  // repeated renders of one view (render --repeat): statistics over `frames`
  std::uint32_t frames = 1;
  std::optional<double> frame_ms_min, frame_ms_max, time_ms_min, time_ms_max;

  // The head's cost model (common/cost_model.hpp): the time it predicted for
  // this node and setting when it asked the frame, before the frame was
  // rendered (absent: no prediction yet, or written before the field existed).
  std::optional<double> predicted_ms;

  // A refinement pass at rest (issue 15.3): pass refine_pass of refine_passes
  // (stride^2) of the reference params on one pixel lattice, the quality
  // that of the tile as shown after it (absent: a frame of the state's params).
  std::optional<std::uint64_t> refine_pass, refine_passes;
};

// JSON has no infinity: +inf is written as the string "inf" (and -inf as
// "-inf"); readers map them back. NaN is never written (the field becomes
// null). Every field is written; absent optionals as null.
nlohmann::json to_json(const MetricRecord& record);
// Strict: unknown record_version (newer major), missing or mistyped fields
// give an Error naming the field. `what` names the source (file:line).
// Unknown extra keys are ignored, so a later minor addition to version 1 stays
// readable. Optional fields read null as absent; non-optional doubles read
// null as NaN (what to_json() made of a NaN). util_source must be "nvml",
// "cpu" or "none", and not "none" when util is set.
Result<MetricRecord> metric_record_from_json(const nlohmann::json& j, const std::string& what);

// The ranges a record from the wire must respect (files keep what they
// hold): every number finite and plausible (times in [0, 1e9] ms, quality in
// its range, util in [0, 100]), counters consistent (non_empty <= samples,
// ert_rays <= rays, rays <= the samples of the low-resolution grid), the view
// and params valid, strings bounded. The message names the field.
Status check_wire_ranges(const MetricRecord& record);

// A double that may be +-inf, as the JSON above encodes it.
nlohmann::json number_or_inf(double value);
Result<double> number_or_inf_from_json(const nlohmann::json& j, const std::string& what);

}  // namespace voltune
