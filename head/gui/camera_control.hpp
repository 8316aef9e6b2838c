#pragma once
// Camera interaction of the head's GUI, without a window: orbit (azimuth /
// elevation around the volume), pan (the look-at point moves in the image
// plane) and zoom (the orbit distance), driven by mouse deltas in pixels and
// key presses. The result is an OrbitSpec plus a world-space pan offset, so a
// view is as easy to store (bookmarks) as to broadcast (Camera).
#include <glm/vec3.hpp>

#include "common/camera.hpp"
#include "head/wall/session_script.hpp"

namespace voltune::gui {

struct CameraPose {
  OrbitSpec orbit{20.0, 15.0, 0.5};
  glm::dvec3 pan{0.0};  // added to eye and look-at point (world units)
  bool operator==(const CameraPose& o) const {
    return orbit.azimuth == o.orbit.azimuth && orbit.elevation == o.orbit.elevation &&
           orbit.distance == o.orbit.distance && pan == o.pan;
  }
};

// The camera of a pose: camera_at(orbit, box) shifted by pan.
Camera camera_of(const CameraPose& pose, const Box& box);

struct CameraControlSettings {
  double orbit_deg_per_px = 0.3;    // mouse drag
  double key_orbit_deg = 5.0;       // one arrow key press
  double zoom_per_step = 0.9;       // distance factor per wheel notch / key press
  double min_distance = 0.05, max_distance = 20.0;
  double max_elevation = 89.0;      // keeps forward and up apart
  double key_pan_fraction = 0.05;   // of the visible height per key press
};

class CameraControl {
 public:
  explicit CameraControl(CameraPose home = {}, CameraControlSettings settings = {});

  const CameraPose& pose() const { return pose_; }
  void set_pose(const CameraPose& pose);
  const CameraPose& home() const { return home_; }
  void reset() { set_pose(home_); }

  // Mouse drag of (dx, dy) pixels: right turns the volume to the right
  // (azimuth decreases), down tilts the view from above.
  void orbit_drag(double dx_px, double dy_px);
  // Pan by a mouse drag over a view `view_height_px` tall: the point under
  // the cursor follows the cursor (exactly at the orbit centre's depth).
  void pan_drag(double dx_px, double dy_px, double view_height_px, const Box& box);
  // Wheel notches (positive: closer).
  void zoom_steps(double steps);

  enum class Key { Left, Right, Up, Down, ZoomIn, ZoomOut, PanLeft, PanRight, PanUp, PanDown, Reset };
  void key(Key key, const Box& box);

  // Counts every change since the last take_changed() (for coalescing:
  // many input events, one state broadcast).
  bool changed() const { return changes_ > 0; }
  unsigned take_changes();

 private:
  void clamp();
  CameraPose pose_;
  CameraPose home_;
  CameraControlSettings settings_;
  unsigned changes_ = 0;
};

}  // namespace voltune::gui
