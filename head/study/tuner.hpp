#pragma once
// The tuner: the setting (sampleDist, imageFactor, toggles) with the best
// worst-case quality over the views of interest whose slowest-node time stays
// within a frame budget on every view, found with far fewer measurements than
// the full grid.
//
// Wall-free: every measurement goes through a callback (MeasureFn), so the
// same search runs on the wall (head/tune_wall.hpp), from the GUI, and on a
// synthetic cost/quality model in the tests.
//
// The search (docs/study.md has the reasoning and the numbers):
//  1. the reference on every view: the required speedup max_v t_ref(v) / budget;
//  2. the anchor (smallest sampleDist, smallest imageFactor, base toggles) on
//     every view, then one axis at a time on the slowest view: t(s) at the
//     anchor's imageFactor, t(f) at the anchor's sampleDist, and every other
//     toggle combination at the anchor;
//  3. the multiplicative model t(v, s, f, g) = t_anchor(v) r_s(s) r_f(f) r_g(g)
//     predicts, for each row (toggles g, sampleDist s), the smallest
//     imageFactor within the budget; the tuner measures that point on every
//     view (slowest predicted first, stopping at the first view over budget)
//     and walks along f to the true boundary;
//  4. branch and bound: quality falls with s and with f (per view), so a
//     row's worst-case quality is at most the quality measured at its
//     smallest f or at a smaller s; rows are visited best bound first and the
//     search stops when no row's bound beats the best feasible point so far;
//  5. the choice is measured again on every view (fresh frames); if it then
//     misses the budget it counts as infeasible and the search goes on.
// A measurement just over the budget is repeated once (Options::recheck_margin).
// Times are assumed to fall with s and with f, quality to fall with s and f;
// the model only decides where to look first. How well the model predicted
// every measurement it was used for is reported (ModelCheck).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "common/result.hpp"
#include "head/study/sweep_grid.hpp"

namespace voltune::tune {

using sweep::Toggle;

enum class Metric { Mssim, Psnr };
std::string_view to_string(Metric m);
Result<Metric> parse_metric(std::string_view text);

struct Measurement {
  double time_ms = 0.0;  // the wall's (slowest node's) time, median over the frames
  double psnr = 0.0;     // dB, +inf for identical images
  double mssim = 0.0;
  std::uint32_t frames = 0;  // frames this measurement rendered
  double quality(Metric m) const { return m == Metric::Mssim ? mssim : psnr; }
};

// Measure `setting` (nullopt: the reference parameters) at view `view`.
// Each call renders new frames (the tuner asks twice for a point only to
// verify its choice). An Error stops the search and is returned by run_tuner().
using MeasureFn = std::function<Result<Measurement>(std::size_t view, const std::optional<RenderParams>& setting)>;

struct Space {
  std::vector<double> sample_dists;   // candidate values (any order; sorted inside)
  std::vector<double> image_factors;
  std::vector<Toggle> toggles;        // searched on/off; the others stay as in base
  RenderParams base;                  // every other parameter, and the anchor's toggle states
};

struct Options {
  double budget_ms = 50.0;
  Metric metric = Metric::Mssim;
  std::size_t views = 1;
  // For the full-grid comparison only: frames a full sweep would spend per
  // (view, setting) and per view's reference.
  std::uint32_t frames_per_setting = 3;
  std::uint32_t reference_frames = 3;
  // A view measured over budget by at most this fraction is measured once
  // more and the faster of the two kept: on a shared machine interference
  // only ever slows a frame down, and one slow measurement next to the
  // boundary must not rule out (with everything slower) a setting that fits.
  // 0: never. Verification keeps a lucky measurement from passing.
  double recheck_margin = 0.2;
  bool verify = true;                  // step 5
  std::size_t max_verifications = 3;
  std::size_t max_evaluations = 0;     // 0: no limit (a safety net for callers)
};

// One call of MeasureFn.
struct Evaluation {
  std::size_t view = 0;
  std::optional<RenderParams> setting;  // nullopt: reference
  Measurement measured;
  std::string phase;                   // "reference", "anchor", "axis", "bound", "search", "recheck", "verify", "fastest"
  std::optional<double> predicted_ms;  // the multiplicative model's time (search and verify)
};

struct ModelCheck {
  std::size_t points = 0;              // measurements with a prediction
  double median_abs_rel_error = 0.0;   // |measured - predicted| / predicted
  double max_abs_rel_error = 0.0;
  double median_rel_error = 0.0;       // signed: > 0 when the model is optimistic
};

struct Progress {
  std::string phase;
  std::size_t evaluations = 0;
  std::uint64_t frames = 0;
  std::size_t estimated_evaluations = 0;  // a rough total, for an ETA
  std::string detail;                     // the setting and view just measured
};
// Return false to cancel (run_tuner() then returns what it has, cancelled = true).
using ProgressFn = std::function<bool(const Progress&)>;

struct TuneResult {
  bool found = false;           // some setting met the budget on every view during the search
  bool feasible = false;        // found, and it passed verification (when verifying)
  bool verified = false;        // the choice was re-measured and still met the budget
  bool cancelled = false;
  RenderParams choice;          // found: the best (verified or not); otherwise the fastest setting measured
  std::vector<Measurement> per_view;  // the choice on every view (the verification when there was one)
  double worst_quality = 0.0;   // min over views of the metric
  double worst_time_ms = 0.0;   // max over views
  std::vector<double> reference_ms;  // per view
  double required_speedup = 0.0;     // max_v reference / budget
  double achieved_speedup = 0.0;     // max_v reference / worst_time_ms
  std::uint64_t frames = 0;          // every frame the search rendered
  std::uint64_t full_grid_frames = 0;
  std::size_t evaluations = 0;
  std::size_t full_grid_evaluations = 0;
  ModelCheck check;
  std::vector<Evaluation> log;
  std::string note;             // why it is not feasible, etc.
};

Result<TuneResult> run_tuner(const Space& space, const Options& options, const MeasureFn& measure,
                        const ProgressFn& progress = {});

nlohmann::json to_json(const TuneResult& r, Metric metric);

// Relative errors of the multiplicative model over (predicted, measured) pairs.
ModelCheck model_check(const std::vector<std::pair<double, double>>& predicted_measured);

}  // namespace voltune::tune
