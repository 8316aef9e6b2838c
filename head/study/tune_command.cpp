#include "head/study/tune_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "common/volume_access.hpp"
#include "common/wall_config.hpp"
#include "head/study/sweep_data.hpp"
#include "head/study/sweep_progress.hpp"
#include "head/study/sweep_run.hpp"
#include "head/study/sweep_views.hpp"
#include "head/study/tune_replay.hpp"
#include "head/study/tune_wall.hpp"

namespace voltune::tune {

CLI::App* add_tune_command(CLI::App& app, TuneCommandOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "tune", "Find the setting with the best worst-case quality over the views within a frame budget");
  cmd->add_option("--wall", o.wall, "Wall configuration (JSON)")->required();
  cmd->add_option("--views", o.views, "Views of interest and scene (JSON, see docs/study.md)")->required();
  cmd->add_option("--budget-ms", o.budget_ms, "Slowest-node time allowed on every view (ms)")
      ->required()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--metric", o.metric, "Quality to maximise: mssim or psnr")->capture_default_str();
  cmd->add_option(sweep::range_flag("sampleDist"), o.sample_dist,
                  "Candidate sampleDist values: LIST or A:B:STEP (default 0.5..4)");
  cmd->add_option(sweep::range_flag("imageFactor"), o.image_factor,
                  "Candidate imageFactor values: LIST or A:B:STEP (default 1..4)");
  cmd->add_option("--toggle", o.toggles, "Also search these on/off: " + sweep::toggle_names());
  cmd->add_option("--view", o.only_views, "Tune for this view of the views file only (repeatable; default: all)");
  cmd->add_option("--out", o.out_dir, "Output folder (metrics.jsonl, tune.json)")->capture_default_str();
  cmd->add_option("--frames", o.frames, "Frames per measurement (overrides the views file's frames_per_setting)")
      ->check(CLI::Range(1, 1000));
  cmd->add_flag("--no-verify", o.no_verify, "Do not re-measure the choice on every view");
  cmd->add_option("--replay", o.replay,
                  "Measure from this sweep folder's metrics.jsonl instead of the wall (the same search, offline)");
  cmd->add_flag("--local", o.local, "Start the wall's display daemons on this machine (and stop them at the end)");
  cmd->add_flag("--quit-nodes", o.quit_nodes, "Tell the display daemons to exit at the end");
  cmd->add_flag("--insecure", o.insecure,
                "Run a wall whose sockets go beyond loopback without CURVE keys (docs/wall.md, security)");
  cmd->add_option("--join-timeout", o.join_timeout_s, "Seconds to wait for every node to join")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 3600.0));
  return cmd;
}

namespace {
std::string quality_text(double v, Metric m) {
  char buf[32];
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::snprintf(buf, sizeof buf, m == Metric::Mssim ? "%.5f" : "%.2f", v);
  return buf;
}
}  // namespace

int run_tune_command(const TuneCommandOptions& o) {
  const auto bad = [](const std::string& message) {
    std::cerr << "voltune-head tune: " << message << "\n";
    return 2;
  };
  auto wall = load_wall_config(o.wall);
  if (!wall) return bad("--wall: " + wall.error().message);
  if (auto s = check_transport_security(*wall, o.insecure, o.wall); !s) return bad(s.error().message);
  auto views = sweep::load_views_config(o.views);
  if (!views) return bad("--views: " + views.error().message);
  if (o.frames) views->frames_per_setting = *o.frames;
  if (!o.only_views.empty()) {
    std::vector<sweep::ViewSpec> kept;
    for (const auto& name : o.only_views) {
      const auto it = std::find_if(views->views.begin(), views->views.end(),
                                   [&](const sweep::ViewSpec& v) { return v.name == name; });
      if (it == views->views.end()) return bad("--view: the views file has no view '" + name + "'");
      kept.push_back(*it);
    }
    views->views = kept;
  }
  auto metric = parse_metric(o.metric);
  if (!metric) return bad(metric.error().message);
  Space space = default_space(views->params);
  if (!o.sample_dist.empty()) {
    auto v = sweep::parse_grid(o.sample_dist, sweep::range_flag("sampleDist"));
    if (!v) return bad(v.error().message);
    space.sample_dists = *v;
  }
  if (!o.image_factor.empty()) {
    auto v = sweep::parse_grid(o.image_factor, sweep::range_flag("imageFactor"));
    if (!v) return bad(v.error().message);
    space.image_factors = *v;
  }
  auto toggles = sweep::parse_toggles(o.toggles, "--toggle");
  if (!toggles) return bad(toggles.error().message);
  space.toggles = *toggles;
  sweep::Grid grid{space.sample_dists, space.image_factors, space.toggles};
  auto settings = sweep::grid_settings(grid, views->params);  // validates the ranges
  if (!settings) return bad(settings.error().message);
  auto box = [&] {
    const VolumeFileScope scope(wall->data_dirs, volume_byte_limit(*wall));
    return sweep::volume_box(views->volume);
  }();
  if (!box) return bad("--views: " + box.error().message);

  Options options;
  options.budget_ms = o.budget_ms;
  options.metric = *metric;
  options.views = views->views.size();
  options.frames_per_setting = views->frames_per_setting;
  options.reference_frames = views->reference_frames;
  options.verify = !o.no_verify;

  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) return bad("--out: cannot create '" + o.out_dir + "': " + ec.message());
  const std::string jsonl = o.out_dir + "/metrics.jsonl";
  std::filesystem::remove(jsonl, ec);

  sweep::WallScene scene{views->volume, views->transfer_function, views->reference_params, {}, {}};
  for (const auto& v : views->views) {
    scene.view_names.push_back(v.name);
    scene.cameras.push_back(camera_at(v.orbit, *box));
  }
  std::printf("voltune-head tune: budget %.2f ms (slowest node) on %zu views of %s on %s; metric %s; grid %zu x %zu "
              "x %zu toggle states = %zu settings\n",
              o.budget_ms, views->views.size(), views->volume.c_str(), wall->name.c_str(), o.metric.c_str(),
              space.sample_dists.size(), space.image_factors.size(), std::size_t{1} << space.toggles.size(),
              settings->size());
  std::fflush(stdout);

  const auto progress = [](sweep::ProgressBar& bar) {
    return [&bar](const Progress& p) {
      bar.set_total(std::max(p.estimated_evaluations, p.evaluations));
      bar.update(p.evaluations, p.phase + ": " + p.detail + " (" + std::to_string(p.frames) + " frames)");
      return true;
    };
  };
  std::optional<Result<TuneResult>> outcome;
  std::unique_ptr<sweep::WallRun> wall_run;
  sweep::ProgressBar bar("tune", 1);
  if (!o.replay.empty()) {
    std::vector<std::string> node_ids;
    for (const auto& n : wall->nodes) node_ids.push_back(n.id);
    auto plan = [&] {
      const VolumeFileScope scope(wall->data_dirs, volume_byte_limit(*wall));
      return sweep::make_plan(*views, grid, node_ids);
    }();
    if (!plan) return bad(plan.error().message);
    auto replay = load_replay(*plan, o.replay);
    if (!replay) return bad(replay.error().message);
    outcome = run_tuner(space, options, replay_measure(*replay), progress(bar));
  } else {
    sweep::WallRunOptions ro;
    ro.wall_path = o.wall;
    ro.local = o.local;
    ro.log_dir = o.out_dir + "/logs";
    ro.reference_cache = o.local ? o.out_dir + "/reference-cache" : "";
    ro.join_timeout_s = o.join_timeout_s;
    ro.quit_nodes = o.quit_nodes;
    ro.insecure = o.insecure;
    auto run = sweep::WallRun::start(*wall, ro, jsonl, scene,
                                     [&bar](const std::string& line) { bar.message("[voltune-head] " + line); });
    if (!run) {
      bar.finish("failed");
      std::cerr << "voltune-head tune: " << run.error().message << "\n";
      return 1;
    }
    wall_run = std::move(run).value();
    outcome = tune_on_wall(wall_run->measurer(), views->params, space, options, progress(bar));
  }
  auto& result = *outcome;
  if (result) {
    bar.set_total(result->evaluations);
    bar.update(result->evaluations, "");
  }
  bar.finish(result ? "done" : "failed");
  if (!result) {
    std::cerr << "voltune-head tune: " << result.error().message << "\n";
    return 1;
  }
  const TuneResult& r = *result;
  std::ofstream(o.out_dir + "/tune.json") << to_json(r, *metric).dump(2) << "\n";

  std::printf("\nreference (slowest node, median of %u frames):", views->reference_frames);
  for (std::size_t v = 0; v < r.reference_ms.size(); ++v) {
    std::printf(" %s %.2f ms%s", views->views[v].name.c_str(), r.reference_ms[v], v + 1 < r.reference_ms.size() ? "," : "");
  }
  std::printf("\nrequired speedup: %.2f (slowest reference / budget %.2f ms)\n", r.required_speedup, o.budget_ms);
  if (r.verified) {
    std::printf("choice: %s  (%s)\n", params_label(r.choice).c_str(),
                o.replay.empty() ? "verified on every view with fresh frames"
                                 : "checked on every view against the sweep's records; a replay renders no frames");
  } else if (r.found) {
    std::printf("choice%s: %s\n", options.verify ? " (NOT verified, see the note)" : " (not verified: --no-verify)",
                params_label(r.choice).c_str());
  } else {
    std::printf("no setting meets the budget; fastest: %s\n", params_label(r.choice).c_str());
  }
  std::printf("| view | time_ms | relPerf | PSNR dB | MS-SSIM |\n|---|---|---|---|---|\n");
  for (std::size_t v = 0; v < r.per_view.size(); ++v) {
    const Measurement& m = r.per_view[v];
    std::printf("| %s | %.2f | %.2f | %s | %s |\n", views->views[v].name.c_str(), m.time_ms,
                m.time_ms > 0.0 ? r.reference_ms[v] / m.time_ms : 0.0, quality_text(m.psnr, Metric::Psnr).c_str(),
                quality_text(m.mssim, Metric::Mssim).c_str());
  }
  std::printf("worst case: %s %s, slowest %.2f ms (budget %.2f ms); achieved speedup %.2f (required %.2f)\n",
              o.metric.c_str(), quality_text(r.worst_quality, *metric).c_str(), r.worst_time_ms, o.budget_ms,
              r.achieved_speedup, r.required_speedup);
  std::printf("search cost: %zu measurements, %llu frames; the full grid: %zu measurements, %llu frames (%.0f %%)\n",
              r.evaluations, static_cast<unsigned long long>(r.frames), r.full_grid_evaluations,
              static_cast<unsigned long long>(r.full_grid_frames),
              r.full_grid_frames > 0 ? 100.0 * static_cast<double>(r.frames) / static_cast<double>(r.full_grid_frames) : 0.0);
  if (r.check.points > 0) {
    std::printf("multiplicative model t = t_anchor * r_s * r_f * r_g: median |error| %.1f %%, max %.1f %% over %zu "
                "predicted measurements (median signed error %+.1f %%)\n",
                100.0 * r.check.median_abs_rel_error, 100.0 * r.check.max_abs_rel_error, r.check.points,
                100.0 * r.check.median_rel_error);
  } else {
    std::printf("multiplicative model: no prediction was checked\n");
  }
  if (!r.note.empty()) std::printf("note: %s\n", r.note.c_str());
  const std::string wrote = o.replay.empty() ? "{metrics.jsonl,tune.json}" : "tune.json (replayed from " + o.replay + ")";
  std::printf("wrote %s/%s\n", o.out_dir.c_str(), wrote.c_str());
  if (wall_run && wall_run->write_failures() > 0) return 1;
  return r.feasible ? 0 : 3;
}

}  // namespace voltune::tune
