#pragma once
// What `gui --demo` knows of the daemons it started: which ended on their
// own, how, and the end of their logs. Polled a few times a second; each
// end is told once on stderr and stays on screen over the wall preview (a
// window waiting for tiles of dead daemons would otherwise wait forever).
#include <chrono>
#include <vector>

#include "head/gui/gui_renderer.hpp"
#include "head/wall/local_wall.hpp"

namespace voltune::gui {

class DaemonWatch {
 public:
  explicit DaemonWatch(LocalWall* daemons) : daemons_(daemons) {}

  // Reaps the daemons that ended (at most every 250 ms); true when one did now.
  bool poll();
  const std::vector<DaemonExit>& exited() const { return exited_; }
  // A red box over the top of the preview naming each one and its log's end.
  void draw(ScreenRect preview) const;

 private:
  LocalWall* daemons_;
  std::vector<DaemonExit> exited_;
  std::chrono::steady_clock::time_point last_poll_{};
};

}  // namespace voltune::gui
