#include "head/study/tune_wall.hpp"

namespace voltune::tune {

Space default_space(const RenderParams& base) {
  Space s;
  s.sample_dists = {0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0};
  s.image_factors = {1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0};
  s.base = base;
  return s;
}

Result<Measurement> measurement_of(const std::vector<sweep::FrameSample>& frames) {
  if (frames.empty()) return make_error("no frames measured");
  const sweep::Summary s = sweep::summarise(frames);
  if (!s.psnr || !s.mssim) return make_error("frames without quality: is the view's reference captured?");
  return Measurement{s.time_ms, *s.psnr, *s.mssim, static_cast<std::uint32_t>(s.frames)};
}

Result<TuneResult> tune_on_wall(sweep::WallMeasurer& measurer, const RenderParams& params, const Space& space,
                                const Options& options, const ProgressFn& progress) {
  const MeasureFn measure = [&](std::size_t view, const std::optional<RenderParams>& setting) -> Result<Measurement> {
    const RenderParams p = setting ? *setting : measurer.scene().reference_params;
    const std::uint32_t frames = setting ? options.frames_per_setting : options.reference_frames;
    auto samples = measurer.measure(view, p, frames);
    if (!samples) return samples.error();
    return measurement_of(*samples);
  };
  return run_tuner(space, options, measure, progress);
}

}  // namespace voltune::tune
