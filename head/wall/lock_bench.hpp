#pragma once
// `voltune-head bench-lock`: the frame lock's round trip on a running wall,
// without rendering cost: frames of a tiny view, the slowest node's own
// frame time subtracted from each lock time. Prints median and p99 and the
// records lost.
#include <CLI/CLI.hpp>

#include <string>

namespace voltune {

struct LockBenchOptions {
  std::string wall;
  std::uint32_t frames = 200;
  bool change_state = false;  // a camera change before every frame, as when flying
  double join_timeout_s = 60;
  bool insecure = false;
};

CLI::App* add_lock_bench_command(CLI::App& app, LockBenchOptions& options);
int run_lock_bench(const LockBenchOptions& options);

}  // namespace voltune
