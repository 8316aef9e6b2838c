#pragma once
// Starts the display daemons of a wall on this machine (one child process
// per node, each with its own log file) and stops them again: what
// `voltune-head --demo` and the tests use. Remote walls are started with
// scripts/launch-wall.sh.
#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "common/wall_config.hpp"

namespace voltune {

struct LocalWallOptions {
  std::string display_binary;  // voltune-display; empty: find_display_binary()
  std::string log_dir = "out/wall-logs";
  std::vector<std::string> extra_args;  // e.g. {"--windowed"} or {"--validate"}
};

// A daemon that ended on its own: which, how, and the end of its log.
struct DaemonExit {
  std::string node;
  pid_t pid = 0;
  std::string how;  // "exited with code 1", "killed by signal 9 (Killed)"
  std::string log_path;
  std::vector<std::string> log_tail;
};

class LocalWall {
 public:
  // Spawns `voltune-display serve --wall WALL --node I` for every node, each
  // with a token file in log_dir (a restarted node is the same daemon to the
  // head) and --exit-with this process (none outlives it, however it ends).
  static Result<std::unique_ptr<LocalWall>> start(const std::string& wall_path, const WallConfig& wall,
                                                  const LocalWallOptions& options);
  // Asks nothing: sends SIGTERM to the daemons still running and reaps them
  // (SIGKILL after 5 s).
  ~LocalWall();
  LocalWall(const LocalWall&) = delete;
  LocalWall& operator=(const LocalWall&) = delete;

  std::size_t running() const;  // children not exited (none is reaped here)
  // Reaps the daemons that ended since the last call (not those ended by
  // kill_node or the destructor) and tells how, with their logs' last lines.
  std::vector<DaemonExit> reap_exited(std::size_t tail_lines = 8);
  const std::vector<pid_t>& pids() const { return pids_; }
  // Kills node `i` (SIGKILL, like a crash) or starts it again.
  void kill_node(std::size_t i);
  Status restart_node(std::size_t i);

 private:
  LocalWall() = default;
  Status spawn(std::size_t i);
  std::string wall_path_;
  LocalWallOptions options_;
  std::string log_of(std::size_t i) const;
  std::vector<pid_t> pids_;
  std::vector<std::string> node_ids_;
};

// What to tell a user whose nodes never joined: "node(s) a, b never joined:
// start them with `scripts/launch-wall.sh WALL start`, or pass --local ...".
std::string never_joined_hint(const std::vector<std::string>& nodes, const std::string& wall_path);

// A file of the project's configs/ folder: $VOLTUNE_CONFIG_DIR, else
// configs/ of the source tree this executable was built from, else ./configs.
std::string find_config(const std::string& name);

// voltune-display next to this executable (../display/ in the build tree,
// the same folder when installed), or $VOLTUNE_DISPLAY.
std::string find_display_binary();

}  // namespace voltune
