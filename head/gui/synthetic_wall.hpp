#pragma once
// `voltune-head gui --synthetic N`: N simulated display nodes inside the
// head's process, speaking the wall protocol over loopback to the head's own
// session, so everything past the sockets (the session's checks, the frame
// lock, the wall link, the plot, the node panel, the preview) runs as with
// real daemons. Each node answers a frame after its record's frame_ms (so
// the slowest node sets the wall's pace, as on a real wall) with the
// synthetic record of head/pcp/synthetic.hpp for the state the frame was
// asked with, and, when asked, a preview tile shaded by the share of the
// volume it covers. No GPU, no daemon processes.
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "common/result.hpp"
#include "common/wall_config.hpp"
#include "head/pcp/synthetic.hpp"

namespace voltune::gui {

// The synthetic wall's configuration: the spec's tiles, one node each,
// head and nodes on loopback, the head's two ports free ones of this machine.
Result<WallConfig> synthetic_wall_config(const pcp::SyntheticSpec& spec);

class SyntheticWall {
 public:
  // Starts the nodes' thread; they say hello until the head's session
  // (bound to `wall`'s ports) welcomes them.
  static std::unique_ptr<SyntheticWall> start(const WallConfig& wall, const pcp::SyntheticSpec& spec);
  ~SyntheticWall();  // stops and joins the thread
  SyntheticWall(const SyntheticWall&) = delete;
  SyntheticWall& operator=(const SyntheticWall&) = delete;

  std::uint64_t frames_answered() const { return frames_answered_; }

 private:
  SyntheticWall(const WallConfig& wall, const pcp::SyntheticSpec& spec);
  void run();

  const WallConfig wall_;
  const pcp::SyntheticSpec spec_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> frames_answered_{0};
  std::thread thread_;
};

}  // namespace voltune::gui
