#include "head/study/tune_replay.hpp"

#include "common/record_store.hpp"
#include "head/study/tune_wall.hpp"

namespace voltune::tune {

Result<Replay> load_replay(const sweep::Plan& plan, const std::string& sweep_dir) {
  const std::string path = sweep_dir + "/metrics.jsonl";
  auto read = read_records(path);
  if (!read) return make_error("--replay: " + read.error().message);
  return Replay{plan, sweep::index_frames(plan, read->records)};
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
