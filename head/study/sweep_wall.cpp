#include "head/study/sweep_wall.hpp"

#include <set>

namespace voltune::sweep {

namespace {
std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}
}  // namespace

WallMeasurer::WallMeasurer(WallSession& session, WallScene scene)
    : session_(session), scene_(std::move(scene)), captured_(scene_.cameras.size(), false) {}

void WallMeasurer::on_record(const MetricRecord& record) {
  if (first_wanted_ > 0 && record.frame_id >= first_wanted_) pending_[record.frame_id].push_back(record);
}

Result<std::vector<FrameSample>> WallMeasurer::measure(std::size_t view, const RenderParams& params,
                                                        std::uint32_t frames, const std::function<void()>& per_frame) {
  if (view >= scene_.cameras.size()) return make_error("no view " + std::to_string(view));
  protocol::State state = session_.state();
  state.volume = scene_.volume;
  state.transfer_function = scene_.transfer_function;
  state.reference_params = scene_.reference_params;
  state.camera = scene_.cameras[view];
  state.params = params;
  if (auto s = session_.set_state(state); !s) return s.error();
  if (!captured_[view]) {
    // Every daemon renders (or finds in its cache) this view's reference
    // before the next frame; later frames of the view carry psnr/mssim.
    session_.command(protocol::CommandKind::CaptureReference);
    captured_[view] = true;
  }
  current_view_ = view;
  pending_.clear();
  first_wanted_ = session_.next_frame_id();
  const std::uint64_t first = first_wanted_;
  const std::size_t nodes = session_.wall().nodes.size();
  const std::string where = "view '" + scene_.view_names.at(view) + "'";
  for (std::uint32_t i = 0; i < frames; ++i) {
    const FrameOutcome out = session_.run_frame(protocol::ImageRequest::None);
    ++frames_rendered_;
    if (!out.failed.empty()) {
      first_wanted_ = 0;
      std::string why;
      for (const auto& [node, message] : out.failed) why += (why.empty() ? "" : "; ") + node + ": " + message;
      return make_error("frame " + std::to_string(out.frame_id) + " (" + where + ") could not be rendered: " + why);
    }
    if (!out.lost.empty()) {
      first_wanted_ = 0;
      return make_error("node(s) " + join(out.lost) + " lost during frame " + std::to_string(out.frame_id) + " (" +
                        where + ")");
    }
    if (out.done.size() < nodes) {
      std::set<std::string> done(out.done.begin(), out.done.end());
      std::vector<std::string> missing;
      for (const auto& n : session_.wall().nodes) {
        if (done.count(n.id) == 0) missing.push_back(n.id);
      }
      first_wanted_ = 0;
      return make_error("frame " + std::to_string(out.frame_id) + " (" + where + ") was rendered without " +
                        join(missing) + " (not live)");
    }
    if (per_frame) per_frame();
  }
  const std::uint64_t last = session_.next_frame_id() - 1;
  const auto missing = session_.drain_records(last, record_timeout);
  if (!missing.empty()) {
    first_wanted_ = 0;
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 5; ++i) {
      list += (i ? ", " : "") + missing[i].first + " frame " + std::to_string(missing[i].second);
    }
    return make_error(std::to_string(missing.size()) + " record(s) did not arrive: " + list);
  }
  std::vector<FrameSample> samples;
  for (std::uint64_t id = first; id <= last; ++id) {
    const auto& records = pending_[id];
    if (records.size() != nodes) {
      first_wanted_ = 0;
      return make_error("frame " + std::to_string(id) + ": " + std::to_string(records.size()) + " records for " +
                        std::to_string(nodes) + " nodes");
    }
    for (const auto& r : records) {
      if (!r.psnr || !r.mssim) {
        first_wanted_ = 0;
        return make_error("frame " + std::to_string(id) + " (" + where + "): node " + r.node +
                          " sent no quality; did its reference capture fail? (see its log)");
      }
    }
    samples.push_back(summarise_frame(records));
  }
  first_wanted_ = 0;
  pending_.clear();
  return samples;
}

}  // namespace voltune::sweep
