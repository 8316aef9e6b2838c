#pragma once
// `voltune-head sweep`: renders, for every view of interest, the reference
// and every setting of a grid on the wall and writes
//   DIR/metrics.jsonl  every record of every node (an interrupted sweep resumes from it)
//   DIR/sweep.csv      per (view, setting): medians, relPerf, psnr, mssim, Pareto flags
//   DIR/sweep.md       the same as a Markdown table, with the multiplicative-model check
//   DIR/sweep.json     the plan, the references, the check, the best setting for --budget-ms
//   DIR/sweep_pcp.png, DIR/sweep_front_VIEW.png   via scripts/plot_sweep.py
// Exit codes: 0 ok, 2 bad input (the message names the flag or field), 1 the
// wall failed (a node lost, records missing).
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace voltune::sweep {

struct SweepCommandOptions {
  std::string wall;
  std::string views;
  std::string sample_dist;
  std::string image_factor;
  std::string toggles;
  std::string out_dir = "out/sweep";
  std::optional<std::uint32_t> frames;  // overrides frames_per_setting
  std::optional<std::uint32_t> reference_frames;  // overrides reference_frames (0: capture only, no timing)
  std::optional<double> budget_ms;      // also report the grid's best setting for this budget
  std::string metric = "mssim";
  bool local = false;
  bool quit_nodes = false;
  bool insecure = false;
  bool no_plots = false;
  double join_timeout_s = 120.0;
};

CLI::App* add_sweep_command(CLI::App& app, SweepCommandOptions& options);
int run_sweep_command(const SweepCommandOptions& options);

}  // namespace voltune::sweep
