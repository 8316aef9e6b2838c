#pragma once
// What `sweep` and `tune` share on the wall: optionally start the wall's
// daemons here (--local), open the head session whose record sink appends to
// DIR/metrics.jsonl and feeds the measurer, wait for every node.
#include <functional>
#include <memory>
#include <string>

#include "common/record_store.hpp"
#include "common/result.hpp"
#include "common/wall_config.hpp"
#include "head/wall/local_wall.hpp"
#include "head/study/sweep_wall.hpp"
#include "head/wall/session.hpp"

namespace voltune::sweep {

struct WallRunOptions {
  std::string wall_path;
  bool local = false;           // spawn the daemons of the wall on this machine, quit them at the end
  std::string log_dir;          // of the local daemons
  std::string reference_cache;  // of the local daemons ("" = their default)
  double join_timeout_s = 120.0;
  bool quit_nodes = false;      // tell remote daemons to exit at the end
  bool insecure = false;        // a wall beyond loopback without CURVE keys
};

class WallRun {
 public:
  // `log` gets the session's events (node lost, errors) and start-up lines.
  static Result<std::unique_ptr<WallRun>> start(const WallConfig& wall, const WallRunOptions& options,
                                                const std::string& jsonl, WallScene scene,
                                                std::function<void(const std::string&)> log);
  ~WallRun();
  WallRun(const WallRun&) = delete;
  WallRun& operator=(const WallRun&) = delete;

  WallMeasurer& measurer() { return *measurer_; }
  WallSession& session() { return *session_; }
  std::uint64_t write_failures() const { return write_failures_; }

 private:
  WallRun() = default;
  WallRunOptions options_;
  std::unique_ptr<LocalWall> local_;  // destroyed last: reaps the daemons after they got quit
  std::unique_ptr<RecordWriter> writer_;
  std::unique_ptr<WallSession> session_;
  std::unique_ptr<WallMeasurer> measurer_;
  std::function<void(const std::string&)> log_;
  std::uint64_t write_failures_ = 0;
};

// scripts/plot_sweep.py: $VOLTUNE_PLOT_SCRIPT, else the source tree's, else ./scripts.
std::string find_plot_script();
// Runs /usr/bin/python3 plot_sweep.py DIR when it has matplotlib and numpy;
// otherwise prints how to run it. Never an error for the caller.
void run_plot_script(const std::string& dir, const std::string& extra_args = "");

}  // namespace voltune::sweep
