#include "head/wall/lock_bench.hpp"

#include <cstdio>
#include <iostream>

#include "common/camera.hpp"
#include "common/statistics.hpp"
#include "common/transfer_function.hpp"
#include "head/wall/session.hpp"

namespace voltune {

CLI::App* add_lock_bench_command(CLI::App& app, LockBenchOptions& o) {
  CLI::App* cmd = app.add_subcommand("bench-lock", "Measure the frame lock's round trip on a running wall");
  cmd->add_option("--wall", o.wall, "Wall configuration (JSON)")->required();
  cmd->add_option("--frames", o.frames, "Frames to time")->capture_default_str()->check(CLI::Range(1u, 1000000u));
  cmd->add_flag("--change-state", o.change_state, "Publish a camera change before every frame");
  cmd->add_option("--join-timeout", o.join_timeout_s, "Seconds to wait for the nodes")->capture_default_str();
  cmd->add_flag("--insecure", o.insecure,
                "Run a wall whose sockets go beyond loopback without CURVE keys (docs/wall.md, security)");
  return cmd;
}

int run_lock_bench(const LockBenchOptions& o) {
  auto wall = load_wall_config(o.wall);
  if (!wall) {
    std::cerr << "voltune-head bench-lock: " << wall.error().message << "\n";
    return 2;
  }
  if (auto s = check_transport_security(*wall, o.insecure, o.wall); !s) {
    std::cerr << "voltune-head bench-lock: " << s.error().message << "\n";
    return 2;
  }
  auto opened = WallSession::open(*wall, {}, {o.insecure});
  if (!opened) {
    std::cerr << "voltune-head bench-lock: " << opened.error().message << "\n";
    return 1;
  }
  WallSession& session = **opened;
  // A view that costs the nodes next to nothing: a tiny volume far away.
  protocol::State state;
  state.volume = "sphere:8";
  const Box box = centred_box({8, 8, 8});
  state.camera = orbit_camera(box, 0, 0, 20.0);
  state.transfer_function = *preset_transfer_function("grey");
  state.reference_params = reference_params(state.params);
  if (auto s = session.set_state(state); !s) {
    std::cerr << "voltune-head bench-lock: " << s.error().message << "\n";
    return 1;
  }
  if (!session.wait_for_nodes(std::chrono::milliseconds(static_cast<long>(o.join_timeout_s * 1000)))) {
    std::cerr << "voltune-head bench-lock: not every node joined\n";
    return 1;
  }
  for (int i = 0; i < 5; ++i) session.run_frame();  // warm-up: pipeline compiles
  std::vector<double> lock, overhead, node;
  std::size_t lost = 0;
  for (std::uint32_t f = 0; f < o.frames; ++f) {
    if (o.change_state) {
      state.camera = orbit_camera(box, f * 0.1, 0, 20.0);
      (void)session.set_state(state);  // a camera on the same orbit: as valid as the first
    }
    const FrameOutcome out = session.run_frame();
    lock.push_back(out.lock_ms);
    overhead.push_back(out.lock_overhead_ms);
    node.push_back(out.slowest_node_ms);
    lost += out.lost.size();
  }
  const auto missing = session.drain_records(session.next_frame_id() - 1, std::chrono::milliseconds(10'000));
  std::printf("# voltune-head bench-lock: %s, %zu nodes, %u frames%s\n", wall->name.c_str(), wall->nodes.size(),
              o.frames, o.change_state ? ", a state change before each" : "");
  std::printf("| | median ms | p99 ms | max ms |\n|---|---|---|---|\n");
  std::printf("| lock (request to last frame_done) | %.3f | %.3f | %.3f |\n", median(lock), percentile(lock, 99),
              percentile(lock, 100));
  std::printf("| slowest node's frame_ms | %.3f | %.3f | %.3f |\n", median(node), percentile(node, 99),
              percentile(node, 100));
  std::printf("| lock overhead (lock - slowest frame_ms) | %.3f | %.3f | %.3f |\n", median(overhead),
              percentile(overhead, 99), percentile(overhead, 100));
  std::printf("nodes lost: %zu, records missing: %zu of %zu\n", lost, missing.size(),
              static_cast<std::size_t>(session.next_frame_id() - 1) * wall->nodes.size());
  return lost == 0 && missing.empty() ? 0 : 1;
}

}  // namespace voltune
