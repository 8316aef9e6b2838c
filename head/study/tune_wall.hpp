#pragma once
// The tuner on the wall, as a library call for `voltune-head tune` and for
// the GUI's "tune to budget" button. Two ways in:
//
// 1. Blocking, on a plain WallSession (what `voltune-head tune` does):
//      sweep::WallScene scene{volume, tf, reference_params, names, cameras_of_the_views_of_interest};
//      sweep::WallMeasurer measurer(session, scene);
//      // while tuning, the session's record sink must also call measurer.on_record(record)
//      auto result = tune::tune_on_wall(measurer, current_params, tune::default_space(current_params),
//                                       options /* budget_ms, metric, views = cameras.size() */,
//                                       [&](const tune::Progress& p) { show(p); return !cancel_pressed; });
//    The progress callback runs after every measurement (a few frames, so
//    seconds on a slow wall); it returns false to cancel (the result then has
//    cancelled = true and the best setting found so far).
//
// 2. Without blocking the GUI's frame loop: call tune::run_tuner() with a
//    MeasureFn of the GUI's own that sets the view and parameters through its
//    wall link, keeps updating and drawing until N frames rendered by every
//    node came back, and returns measurement_of(their frames) (each frame's
//    records through sweep::summarise_frame). The tuner itself never touches
//    the wall, so it does not care how the frames were obtained.
//
// Either way, afterwards the wall shows the last setting measured: set the
// chosen one (result->choice, whole parameters) or the user's.
#include <cstdint>
#include <vector>

#include "common/render_params.hpp"
#include "common/result.hpp"
#include "head/study/sweep_wall.hpp"
#include "head/study/tuner.hpp"

namespace voltune::tune {

// The grid the tuner searches when the user gives none: sampleDist
// 0.5..4 and imageFactor 1..4 in roughly geometric steps, no toggles.
Space default_space(const RenderParams& base);

// Medians over the frames (time_ms of the slowest node, pooled quality);
// an Error when a frame has no quality (no reference captured at that view).
Result<Measurement> measurement_of(const std::vector<sweep::FrameSample>& frames);

// Measures through `measurer`: a setting as it is (whole RenderParams),
// the reference with the scene's reference_params; frames_per_setting and
// reference_frames frames each (medians over them).
Result<TuneResult> tune_on_wall(sweep::WallMeasurer& measurer, const RenderParams& params, const Space& space,
                                const Options& options, const ProgressFn& progress = {});

}  // namespace voltune::tune
