#pragma once
// The transfer-function editor without a window (tf_editor_panel.cpp draws
// it): control points in normalised coordinates (x = the TF's value in
// [0, 1], y = opacity in [0, 1]), the selection, undo / redo, hit testing,
// the name an edited TF goes by, and the volume's histogram in log scale.
//
// Every edit keeps the points valid (validate() in common/transfer_function:
// values strictly increasing, at least kMinGap apart where the editor puts
// them, everything in [0, 1]). An edit that changes nothing is not one: it
// returns false and leaves the undo stack alone.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "common/result.hpp"
#include "common/transfer_function.hpp"
#include "common/volume.hpp"

namespace voltune::gui {

// The volume's normalised values (what the TF is defined on) in `bins` equal
// bins over [0, 1]; value v falls into bin min(floor(v * bins), bins - 1).
struct Histogram {
  std::vector<std::uint64_t> counts;
  std::uint64_t total = 0;
  bool empty() const { return counts.empty(); }
  // Per bin log(1 + count) / log(1 + the largest count), in [0, 1]; 0 for an
  // empty bin, 1 for the fullest one (all 0 when every bin is empty).
  std::vector<float> log_heights() const;
};
Histogram histogram_of(const Volume& volume, std::size_t bins = 256);

// The name of an edited TF: BASE*XXXXXXXX, XXXXXXXX the first 8 hex digits
// of tf_fingerprint(tf). A BASE that already ends in *XXXXXXXX (a TF exported
// after an edit and loaded again) loses that suffix first; BASE is cut to
// 200 bytes (the protocol allows 256 for the name).
std::string edited_tf_name(const std::string& base, const TransferFunction& tf);

// Exactly equal values and colours, point by point.
bool same_points(const std::vector<TfPoint>& a, const std::vector<TfPoint>& b);

class TfEditorModel {
 public:
  // The closest two points' values may come when the editor moves or adds them.
  static constexpr double kMinGap = 1.0 / 1024.0;
  static constexpr std::size_t kMaxUndo = 256;

  // Starts from `tf` (valid, as load_transfer_function returns it), whose
  // name is the base of the edited names.
  explicit TfEditorModel(TransferFunction tf);

  // The TF to send: named as it was loaded while its points are the loaded
  // ones, edited_tf_name(base, ·) otherwise.
  const TransferFunction& tf() const { return tf_; }
  const std::vector<TfPoint>& points() const { return tf_.points; }
  const std::string& base_name() const { return base_.name; }
  // Counts every change (edits, undo, redo, load): the sender compares it
  // with the revision it sent last, so a drag goes out at most once a frame.
  std::uint64_t revision() const { return revision_; }
  bool edited() const { return !same_points(tf_.points, base_.points); }

  std::optional<std::size_t> selected() const { return selected_; }
  void select(std::optional<std::size_t> index);

  // --- edits (each one undo step, except within a gesture, see below)
  // A point at `value` with opacity `alpha` (both clamped into [0, 1]) and
  // the colour the TF has there now; nullopt (nothing changed) when a point
  // is within kMinGap of `value`. Selects the new point.
  std::optional<std::size_t> add_point(double value, double alpha);
  // The same with a colour of its own.
  std::optional<std::size_t> add_point(const TfPoint& point);
  // Moves point `index` to `value` (kept between its neighbours, kMinGap
  // from each) and `alpha` (clamped into [0, 1]). False when out of range or
  // nothing moved.
  bool move_point(std::size_t index, double value, double alpha);
  // Deletes point `index`; the last remaining point is never deleted.
  bool remove_point(std::size_t index);
  // The colour of point `index` (each channel clamped into [0, 1]).
  // Consecutive colour changes of the same point with nothing else between
  // them are one undo step (a colour picker reports every change).
  bool set_colour(std::size_t index, const glm::dvec3& rgb);
  // All points at once (script "tf_points"); an error for an invalid set.
  Result<bool> set_points(const std::vector<TfPoint>& points);
  // A preset or file, loaded: an undoable edit too, and the new base name.
  bool load(TransferFunction tf);

  // A gesture (a drag) makes one undo step of all the edits within it.
  void begin_gesture();
  void end_gesture();
  bool in_gesture() const { return gesture_.has_value(); }

  bool can_undo() const { return !undo_.empty(); }
  bool can_redo() const { return !redo_.empty(); }
  bool undo();
  bool redo();
  std::size_t undo_depth() const { return undo_.size(); }

  // The point under (x, y) (normalised coordinates): the nearest whose
  // distance, with x scaled by 1 / rx and y by 1 / ry, is at most 1; rx and ry
  // are the pick radius in normalised units along each axis (a radius in
  // pixels divided by the plot's width and height).
  std::optional<std::size_t> hit(double x, double y, double rx, double ry) const;

 private:
  struct Snapshot {
    TransferFunction base;  // what was loaded (name and points)
    std::vector<TfPoint> points;
    std::optional<std::size_t> selected;
  };
  Snapshot snapshot() const;
  void restore(const Snapshot& s);
  void before_edit(bool merge_colour = false, std::size_t colour_index = 0);
  void changed();

  TransferFunction base_;
  TransferFunction tf_;
  std::optional<std::size_t> selected_;
  std::vector<Snapshot> undo_, redo_;
  std::optional<Snapshot> gesture_;  // the state before the open gesture
  std::optional<std::size_t> colour_run_;  // the point the last edit recoloured, if it was a colour edit
  std::uint64_t revision_ = 0;
};

}  // namespace voltune::gui
