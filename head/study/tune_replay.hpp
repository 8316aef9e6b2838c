#pragma once
// The tuner on a finished sweep instead of the wall (`voltune-head tune
// --replay DIR`): every measurement is looked up in DIR/metrics.jsonl (the
// medians the sweep's table shows), so the search can be compared with the
// grid's best on the very same data, free of the drift between two runs.
#include <string>

#include "common/result.hpp"
#include "head/study/sweep_data.hpp"
#include "head/study/tuner.hpp"

namespace voltune::tune {

// `plan` names the views and the settings; the records are the sweep's.
// A (view, setting) the sweep did not measure is an Error naming both.
struct Replay {
  sweep::Plan plan;
  sweep::Indexed frames;
};
Result<Replay> load_replay(const sweep::Plan& plan, const std::string& sweep_dir);
MeasureFn replay_measure(const Replay& replay);

}  // namespace voltune::tune
