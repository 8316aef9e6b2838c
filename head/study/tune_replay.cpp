#include "head/study/tune_replay.hpp"

#include "common/record_store.hpp"
#include "head/study/tune_wall.hpp"

namespace voltune::tune {

Result<Replay> load_replay(const sweep::Plan& plan, const std::string& sweep_dir) {
  const std::string path = sweep_dir + "/metrics.jsonl";
  auto read = read_records(path);
  if (!read) return make_error("--replay: " + read.error().message);
  Replay replay{plan, sweep::index_frames(plan, read->records)};
  // The tuner may ask for any setting of the grid: a grid wider than the
  // sweep's is a usage error found before the search, not a failure in it.
  std::size_t missing = 0;
  std::string first;
  for (std::size_t v = 0; v < plan.config.views.size(); ++v) {
    const std::string& name = plan.config.views[v].name;
    if (replay.frames.reference.at(v).empty()) {
      if (missing++ == 0) first = "the reference at view '" + name + "'";
    }
    for (std::size_t k = 0; k < plan.settings.size(); ++k) {
      if (!replay.frames.frames.at(v).at(k).empty()) continue;
      if (missing++ == 0) first = params_label(plan.settings[k]) + " at view '" + name + "'";
    }
  }
  if (missing > 0) {
    const std::size_t asked = plan.config.views.size() * (plan.settings.size() + 1);
    return make_error("--replay: " + path + " lacks " + std::to_string(missing) + " of the " + std::to_string(asked) +
                      " measurements this grid needs (first: " + first +
                      "); replay with the sweep's own grid flags and views file");
  }
  return replay;
}

MeasureFn replay_measure(const Replay& replay) {
  return [&replay](std::size_t view, const std::optional<RenderParams>& setting) -> Result<Measurement> {
    const std::string& name = replay.plan.config.views.at(view).name;
    if (!setting) {
      const auto& frames = replay.frames.reference.at(view);
      if (frames.empty()) return make_error("--replay: the sweep has no reference frames of view '" + name + "'");
      const sweep::Summary s = sweep::summarise(frames);
      return Measurement{s.time_ms, s.psnr.value_or(0.0), s.mssim.value_or(0.0), static_cast<std::uint32_t>(s.frames)};
    }
    for (std::size_t k = 0; k < replay.plan.settings.size(); ++k) {
      if (!same_params(replay.plan.settings[k], *setting)) continue;
      const auto& frames = replay.frames.frames.at(view).at(k);
      if (frames.empty()) break;
      return measurement_of(frames);
    }
    return make_error("--replay: the sweep has no frames of " + params_label(*setting) + " at view '" + name + "'");
  };
}

}  // namespace voltune::tune
