#pragma once
// `voltune-head run`: a batch session on the wall. Writes DIR/metrics.jsonl
// (every record of every node), DIR/wall.png (the assembled wall of the last
// frame) and DIR/summary.json, and prints the summary. Exit code 0 only when
// every node took part in every frame and every record arrived.
#include <chrono>
#include <limits>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "common/wall_config.hpp"
#include "head/wall/session_script.hpp"

namespace voltune {

struct RunOptions {
  std::string out_dir = "out/session";
  std::chrono::milliseconds join_timeout{60'000};  // for every node to say hello
  bool quit_nodes = false;                         // send quit at the end
  // An out_dir holding an earlier run's files is refused unless this is set
  // (then they are removed first, so no stale summary sits beside new records).
  bool overwrite = false;
  bool insecure = false;  // a wall beyond loopback without CURVE keys
  // Start the wall's daemons on this machine for the run (needs wall_path).
  bool local = false;
  // Override the script's top-level budget_ms and controller (--budget-ms, --controller).
  std::optional<double> budget_ms;
  std::string controller;
  std::string wall_path;
  std::string script_path = "session script";  // names the script in errors
};

struct RunCommandOptions {
  std::string wall;
  std::string script;
  RunOptions run;
  double join_timeout_s = 60.0;
  double budget_ms = std::numeric_limits<double>::quiet_NaN();  // NaN: not given (the script's)
  // A shorter run of the same script: every step's frames times this (at
  // least 1), the same camera paths sampled more coarsely.
  double frame_scale = 1.0;
};

// Exit codes of run_session besides 0 (all well), 1 (a node missed frames,
// records are missing, a node could not render) and 2 (bad input): a run
// stopped by SIGINT or SIGTERM returns 128 + the signal, after writing the
// summary of what it did ("interrupted" in summary.json).

CLI::App* add_run_command(CLI::App& app, RunCommandOptions& options);
int run_run_command(const RunCommandOptions& options);

// The session itself; returns the exit code.
int run_session(const WallConfig& wall, const SessionScript& script, const RunOptions& options);

}  // namespace voltune
