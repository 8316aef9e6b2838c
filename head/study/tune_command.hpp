#pragma once
// `voltune-head tune`: the setting with the best worst-case quality over the
// views of interest within a frame budget (head/tuner.hpp), on the wall.
// Prints the choice, its quality per view, the required and achieved
// speedup, the frames the search cost against the full grid and how well the
// multiplicative model predicted; writes DIR/metrics.jsonl and DIR/tune.json.
// --replay SWEEP_DIR runs the same search on a finished sweep's records.
// Exit codes: 0 a setting meets the budget (verified with fresh frames unless
// --no-verify), 3 none does (or the choice failed its verification), 2 bad
// input (a --replay sweep that lacks a setting of the grid too), 1 the wall
// failed.
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace voltune::tune {

struct TuneCommandOptions {
  std::string wall;
  std::string views;
  double budget_ms = 50.0;
  std::string metric = "mssim";
  std::string sample_dist;   // empty: default_space()
  std::string image_factor;
  std::string toggles;
  std::string out_dir = "out/tune";
  std::vector<std::string> only_views;  // --view: tune for these views of the file only
  std::optional<std::uint32_t> frames;
  bool no_verify = false;
  std::string replay;  // a sweep folder: measure from its records instead of the wall
  bool local = false;
  bool quit_nodes = false;
  bool insecure = false;
  double join_timeout_s = 120.0;
};

CLI::App* add_tune_command(CLI::App& app, TuneCommandOptions& options);
int run_tune_command(const TuneCommandOptions& options);

}  // namespace voltune::tune
