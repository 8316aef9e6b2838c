#include "head/study/sweep_command.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "common/record_store.hpp"
#include "common/volume_access.hpp"
#include "common/wall_config.hpp"
#include "head/study/sweep_data.hpp"
#include "head/study/sweep_progress.hpp"
#include "head/study/sweep_run.hpp"
#include "head/study/tuner.hpp"

namespace voltune::sweep {

CLI::App* add_sweep_command(CLI::App& app, SweepCommandOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "sweep", "Render the reference and every setting of a grid at every view of interest; tables, Pareto fronts, plots");
  cmd->add_option("--wall", o.wall, "Wall configuration (JSON)")->required();
  cmd->add_option("--views", o.views, "Views of interest and scene (JSON, see docs/study.md)")->required();
  cmd->add_option(range_flag("sampleDist"), o.sample_dist, "sampleDist values: LIST (0.5,1,2) or A:B:STEP")->required();
  cmd->add_option(range_flag("imageFactor"), o.image_factor, "imageFactor values: LIST or A:B:STEP")->required();
  cmd->add_option("--toggle", o.toggles, "Also sweep these on/off: " + toggle_names() + " (each doubles the grid)");
  cmd->add_option("--out", o.out_dir, "Output folder (resumes from its metrics.jsonl)")->capture_default_str();
  cmd->add_option("--frames", o.frames, "Frames per setting (overrides the views file's frames_per_setting)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--reference-frames", o.reference_frames,
                 "Frames of the reference per view (overrides the views file; 0: no reference timing, no relPerf)")
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--budget-ms", o.budget_ms, "Also report the grid's best setting within this slowest-node time")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--metric", o.metric, "Quality for --budget-ms: mssim or psnr")->capture_default_str();
  cmd->add_flag("--local", o.local, "Start the wall's display daemons on this machine (and stop them at the end)");
  cmd->add_flag("--quit-nodes", o.quit_nodes, "Tell the display daemons to exit at the end");
  cmd->add_flag("--insecure", o.insecure,
                "Run a wall whose sockets go beyond loopback without CURVE keys (docs/wall.md, security)");
  cmd->add_flag("--no-plots", o.no_plots, "Do not run scripts/plot_sweep.py");
  cmd->add_option("--join-timeout", o.join_timeout_s, "Seconds to wait for every node to join")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 3600.0));
  return cmd;
}

namespace {

nlohmann::json opt_json(const std::optional<double>& v) { return v ? number_or_inf(*v) : nlohmann::json(nullptr); }

nlohmann::json summary_json(const Plan& plan, const Table& table, const std::optional<GridChoice>& choice,
                            const std::optional<double>& budget, std::string_view metric,
                            std::uint64_t frames_before, std::uint64_t frames_rendered) {
  nlohmann::json j;
  j["volume"] = plan.config.volume;
  j["transfer_function"] = plan.config.transfer_function_text;
  j["frames_per_setting"] = plan.config.frames_per_setting;
  j["reference_frames"] = plan.config.reference_frames;
  j["reference_params"] = plan.config.reference_params.to_json();
  j["grid"] = {{"sampleDist", plan.grid.sample_dists}, {"imageFactor", plan.grid.image_factors}};
  for (Toggle t : plan.grid.toggles) j["grid"]["toggles"].push_back(std::string(t->toggle_name()));
  j["settings"] = plan.settings.size();
  j["frames_resumed"] = frames_before;
  j["frames_rendered"] = frames_rendered;
  for (std::size_t v = 0; v < plan.config.views.size(); ++v) {
    nlohmann::json view = {{"name", plan.config.views[v].name}, {"camera", plan.config.views[v].camera_text}};
    for (const auto& r : table.rows) {
      if (r.view == v && r.reference) {
        view["reference_time_ms"] = r.summary.time_ms;
        view["reference_frame_ms"] = r.summary.frame_ms;
        view["reference_frames"] = r.summary.frames;
        view["daemon_reference_ms"] = opt_json(r.summary.reference_ms);
      }
    }
    const auto& c = table.checks[v];
    view["multiplicative_check"] = {{"points", c.points},
                                    {"median_abs_rel_error", c.median_abs_rel_error},
                                    {"max_abs_rel_error", c.max_abs_rel_error}};
    j["views"].push_back(view);
  }
  j["multiplicative_check"] = {{"points", table.check.points},
                               {"median_abs_rel_error", table.check.median_abs_rel_error},
                               {"max_abs_rel_error", table.check.max_abs_rel_error}};
  if (budget && choice) {
    j["budget"] = {{"budget_ms", *budget}, {"metric", std::string(metric)}, {"found", choice->found}};
    if (choice->found) {
      j["budget"]["order"] = choice->order;
      j["budget"]["setting"] = sweep_json(choice->setting);
      j["budget"]["worst_quality"] = number_or_inf(choice->worst_quality);
      j["budget"]["worst_time_ms"] = choice->worst_time_ms;
    }
  }
  for (const auto& r : table.rows) {
    j["rows"].push_back({{"view", plan.config.views[r.view].name},
                         {"kind", r.reference ? "reference" : "setting"},
                         {"order", r.order},
                         {"setting", sweep_json(r.setting)},
                         {"frames", r.summary.frames},
                         {"time_ms", r.summary.time_ms},
                         {"frame_ms", r.summary.frame_ms},
                         {"relPerf", opt_json(r.rel_perf)},
                         {"psnr", opt_json(r.summary.psnr)},
                         {"mssim", opt_json(r.summary.mssim)},
                         {"predicted_ms", opt_json(r.predicted_ms)},
                         {"pareto_mssim", r.pareto_mssim},
                         {"pareto_psnr", r.pareto_psnr}});
  }
  return j;
}

}  // namespace

int run_sweep_command(const SweepCommandOptions& o) {
  const auto bad = [](const std::string& message) {
    std::cerr << "voltune-head sweep: " << message << "\n";
    return 2;
  };
  auto wall = load_wall_config(o.wall);
  if (!wall) return bad("--wall: " + wall.error().message);
  // Bad input (exit 2) before anything is written or started.
  if (auto s = check_transport_security(*wall, o.insecure, o.wall); !s) return bad(s.error().message);
  auto views = load_views_config(o.views);
  if (!views) return bad("--views: " + views.error().message);
  if (o.frames) views->frames_per_setting = *o.frames;
  if (o.reference_frames) views->reference_frames = *o.reference_frames;
  Grid grid;
  auto sd = parse_grid(o.sample_dist, range_flag("sampleDist"));
  if (!sd) return bad(sd.error().message);
  grid.sample_dists = *sd;
  auto f = parse_grid(o.image_factor, range_flag("imageFactor"));
  if (!f) return bad(f.error().message);
  grid.image_factors = *f;
  auto toggles = parse_toggles(o.toggles, "--toggle");
  if (!toggles) return bad(toggles.error().message);
  grid.toggles = *toggles;
  auto metric = tune::parse_metric(o.metric);
  if (!metric) return bad(metric.error().message);
  std::vector<std::string> node_ids;
  for (const auto& n : wall->nodes) node_ids.push_back(n.id);
  auto plan = [&] {  // it loads the volume for its box: the wall's data folders and limit hold
    const VolumeFileScope scope(wall->data_dirs, volume_byte_limit(*wall));
    return make_plan(*views, grid, node_ids);
  }();
  if (!plan) return bad(plan.error().message);

  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) return bad("--out: cannot create '" + o.out_dir + "': " + ec.message());
  const std::string jsonl = o.out_dir + "/metrics.jsonl";

  // Resume: what the file already holds.
  const auto load = [&]() -> Result<std::vector<MetricRecord>> {
    if (!std::filesystem::exists(jsonl)) return std::vector<MetricRecord>{};
    auto read = read_records(jsonl);
    if (!read) return read.error();
    for (const auto& s : read->skipped) std::fprintf(stderr, "voltune-head sweep: skipped %s\n", s.c_str());
    return std::move(read->records);
  };
  auto before = load();
  if (!before) return bad(before.error().message);
  const Indexed had = index_frames(*plan, *before);
  const Todo work = todo(*plan, had);
  const std::uint64_t full =
      plan->config.views.size() *
      (plan->config.reference_frames + static_cast<std::uint64_t>(plan->settings.size()) * plan->config.frames_per_setting);
  std::printf("voltune-head sweep: %zu views x (reference + %zu settings) x %u frames = %llu frames on %s\n",
              plan->config.views.size(), plan->settings.size(), plan->config.frames_per_setting,
              static_cast<unsigned long long>(full), wall->name.c_str());
  if (work.total < full) {
    std::printf("resuming: %llu of %llu frames already in %s (%zu wall frames read, %zu of other scenes or "
                "settings, %zu incomplete)\n",
                static_cast<unsigned long long>(full - work.total), static_cast<unsigned long long>(full),
                jsonl.c_str(), had.frames_total, had.frames_foreign, had.frames_incomplete);
  }
  std::fflush(stdout);

  int rc = 0;
  std::uint64_t rendered = 0;
  if (work.total > 0) {
    WallRunOptions ro;
    ro.wall_path = o.wall;
    ro.local = o.local;
    ro.log_dir = o.out_dir + "/logs";
    ro.reference_cache = o.local ? o.out_dir + "/reference-cache" : "";
    ro.join_timeout_s = o.join_timeout_s;
    ro.quit_nodes = o.quit_nodes;
    ro.insecure = o.insecure;
    WallScene scene{plan->config.volume, plan->config.transfer_function, plan->config.reference_params, {},
                    plan->cameras};
    for (const auto& v : plan->config.views) scene.view_names.push_back(v.name);
    ProgressBar bar("sweep", work.total);
    auto run = WallRun::start(*wall, ro, jsonl, scene, [&bar](const std::string& line) { bar.message("[voltune-head] " + line); });
    if (!run) {
      bar.finish("failed");
      std::cerr << "voltune-head sweep: " << run.error().message << "\n";
      return 1;
    }
    WallMeasurer& m = (*run)->measurer();
    std::string status;
    const auto tick = [&]() { bar.update(++rendered, status); };
    for (std::size_t v = 0; v < plan->config.views.size() && rc == 0; ++v) {
      if (!work.view_needed(v)) continue;
      const std::string view = plan->config.views[v].name;
      const auto fail = [&](const Error& e) {
        bar.message("voltune-head sweep: " + e.message);
        rc = 1;
      };
      if (work.reference[v] > 0) {
        status = view + ": reference";
        bar.update(rendered, status + " (capturing)");
        auto r = m.measure(v, plan->config.reference_params, work.reference[v], tick);
        if (!r) {
          fail(r.error());
          break;
        }
      }
      for (std::size_t k = 0; k < plan->settings.size(); ++k) {
        if (work.frames[v][k] == 0) continue;
        status = view + ": " + params_label(plan->settings[k]);
        auto r = m.measure(v, plan->settings[k], work.frames[v][k], tick);
        if (!r) {
          fail(r.error());
          break;
        }
      }
    }
    bar.finish(rc == 0 ? "done" : "stopped: rerun the same command to resume");
    if ((*run)->write_failures() > 0) {
      std::cerr << "voltune-head sweep: " << (*run)->write_failures() << " record(s) could not be written to " << jsonl
                << "\n";
      rc = 1;
    }
  }

  // The table from the file: the records of this run and of earlier ones.
  auto after = load();
  if (!after) {
    std::cerr << "voltune-head sweep: " << after.error().message << "\n";
    return 1;
  }
  const Indexed have = index_frames(*plan, *after);
  // Frames rendered that match none of the views (another volume string, a
  // camera of another box) would make an empty table: that is an error.
  const std::size_t matched = have.frames_total - have.frames_foreign;
  if (have.frames_total > 0 && matched == 0) {
    std::string seen;
    for (const auto& r : *after) {
      if (seen.find("'" + r.volume + "'") == std::string::npos && seen.size() < 400) seen += (seen.empty() ? "'" : ", '") + r.volume + "'";
    }
    std::cerr << "voltune-head sweep: none of the " << have.frames_total << " wall frames in " << jsonl
              << " is of this views file's scene (volume '" << plan->config.volume << "'); the records name " << seen
              << ": a views file of another scene, or records of another sweep in this --out\n";
    return 1;
  }
  const Table table = make_table(*plan, have);
  const std::string md = table_markdown(*plan, table);
  if (auto s = write_table_csv(o.out_dir + "/sweep.csv", *plan, table); !s) {
    std::cerr << "voltune-head sweep: " << s.error().message << "\n";
    return 1;
  }
  std::ofstream(o.out_dir + "/sweep.md") << md;
  std::optional<GridChoice> choice;
  if (o.budget_ms) choice = best_under_budget(*plan, table, *o.budget_ms, *metric == tune::Metric::Mssim);
  std::ofstream(o.out_dir + "/sweep.json")
      << summary_json(*plan, table, choice, o.budget_ms, tune::to_string(*metric), full - work.total, rendered).dump(2)
      << "\n";
  std::printf("\n%s\n", md.c_str());
  if (choice) {
    if (choice->found) {
      std::printf("best of the grid within %.2f ms on every view (%s): #%zu %s: worst %s %.5g, worst time %.2f ms\n",
                  *o.budget_ms, o.metric.c_str(), choice->order, params_label(choice->setting).c_str(), o.metric.c_str(),
                  choice->worst_quality, choice->worst_time_ms);
    } else {
      std::printf("no setting of the grid stays within %.2f ms on every view\n", *o.budget_ms);
    }
  }
  std::printf("wrote %s/{metrics.jsonl,sweep.csv,sweep.md,sweep.json}\n", o.out_dir.c_str());
  std::fflush(stdout);
  if (!o.no_plots) run_plot_script(o.out_dir);
  return rc;
}

}  // namespace voltune::sweep
