#pragma once
// The parallel-coordinates model of the head: which axes show and in which
// order, their ranges and scales, the bounded history of records, how lines
// are coloured, the brushes and the selection they make, and the geometry a
// view draws (points per line, axis ends, bands and ticks). Pure logic: no
// window, no drawing; tested without one.
//
// Not thread-safe: one thread (the GUI's) owns the model; the session hands
// records over to it.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/metric_record.hpp"
#include "common/result.hpp"
#include "head/pcp/axes.hpp"
#include "head/pcp/brush.hpp"
#include "head/pcp/colour.hpp"
#include "head/pcp/history.hpp"

namespace voltune::pcp {

enum class Aggregation : std::uint8_t {
  PerNode,  // one line per (frame, node)
  Global,   // one line per frame for the whole wall (aggregate_frame)
};

enum class ColourMode : std::uint8_t {
  ByNode,         // node_colour(node); wall lines kWallColour
  Chronological,  // chronological_colour(age rank of the frame among the lines)
};

// A brushed line, with what the GUI needs to offer "go back to this setting".
struct SelectedFrame {
  std::size_t node = kNoNode;  // kNoNode for a wall line
  std::string node_id;         // "" for a wall line
  std::uint64_t frame_id = 0;
  RenderParams params;
  bool mixed = false;          // wall line whose nodes had different parameters
  std::size_t node_count = 1;
  std::optional<double> time_ms, frame_ms, samples, ert_percent, psnr, mssim;
  AxisValues values{};         // every axis (NaN = absent)
};

struct Margins {
  float left = 48.0f, right = 48.0f, top = 28.0f, bottom = 28.0f;
};

struct Point2 {
  float x = 0.0f, y = 0.0f;
};

// Screen coordinates: x to the right, y down (ImGui / Vulkan), the whole plot
// inside [margins.left, width - margins.right] x [margins.top, height - margins.bottom].
struct PolylineGeometry {
  std::size_t line = 0;                 // index into lines()
  std::size_t node = kNoNode;
  std::uint64_t frame_id = 0;
  std::vector<Point2> points;           // one per visible axis, in axis order
  std::vector<AxisPosition::Kind> kinds;  // where each point sits (Inside or a band)
  Rgba colour;
  bool selected = true;
};

struct TickGeometry {
  float y = 0.0f;
  double value = 0.0;
  std::string label;
};

struct AxisGeometry {
  AxisId id{};
  std::string_view label, unit;
  float x = 0.0f;
  float y_bottom = 0.0f, y_top = 0.0f;  // the axis ends, t = 0 and t = 1
  // Band centres (the data-high bands are below the axis when inverted).
  float y_above = 0.0f, y_below = 0.0f, y_pos_infinite = 0.0f, y_neg_infinite = 0.0f, y_missing = 0.0f;
  float band_height = 0.0f;
  AxisRange range;
  AxisSettings settings;
  std::vector<TickGeometry> ticks;
  // Brush spans [y0, y1] with y0 <= y1 (see brush_span), in brush order.
  std::vector<std::pair<float, float>> brush_y;
};

class PcpModel {
 public:
  PcpModel();

  // --- data
  // Extracts every axis value now (cached) and files the record under its
  // node; an unknown node id gets the next node index.
  AddOutcome add(const MetricRecord& record);
  // At scale: while holding, add() files records aside (held()); release_held()
  // puts them all in at once, so lines, ranges and what views derive from
  // them are recomputed once per batch, not once per wall frame.
  void set_holding(bool holding);  // false releases what is held
  bool holding() const { return holding_; }
  std::size_t held() const { return held_.size(); }
  void release_held();
  void set_history_frames(std::size_t n);  // default 20; shrinking trims each node's oldest
  std::size_t history_frames() const { return history_.frames(); }
  void clear();                             // history and its counters; settings, brushes stay
  std::uint64_t dropped_old() const { return history_.dropped_old(); }
  std::uint64_t replaced() const { return history_.replaced(); }
  const PcpHistory& history() const { return history_; }

  // Node order (node index = position): the wall file's order, set before
  // records arrive so colours match the wall preview; ids not listed keep
  // coming after, in order of arrival. Existing history is renumbered, but
  // brushes on the node axis are not.
  void set_nodes(const std::vector<std::string>& ids);
  const std::vector<std::string>& node_ids() const { return node_ids_; }
  std::optional<std::size_t> node_index(std::string_view id) const;

  // Refinement passes at rest (records with a refine_pass): hidden by
  // default; shown, they draw in kRefinementColour under the user's frames.
  // Either way the newest frames of the user's own settings stay in the plot
  // (the history keeps the two kinds apart, see history.hpp).
  void set_show_refinement(bool show);
  bool show_refinement() const { return show_refinement_; }

  void set_aggregation(Aggregation a);
  Aggregation aggregation() const { return aggregation_; }
  // The lines of the current aggregation, oldest frame first (cached; the
  // reference stays valid, its contents change with the next record or setting).
  const std::vector<PcpLine>& lines() const;

  // --- axes
  // Every axis in display order; visible_axes() is the visible subset in that order.
  const std::vector<AxisId>& axis_order() const { return order_; }
  std::vector<AxisId> visible_axes() const;
  void set_visible(AxisId id, bool visible);
  bool visible(AxisId id) const { return settings_[index_of(id)].visible; }
  // Drag-to-reorder: the axis at index `from` ends up at index `to`, the ones
  // between shift by one. move_axis indexes axis_order(); move_visible_axis
  // indexes visible_axes() and leaves hidden axes where they are. Out-of-range
  // indices: no change, false.
  bool move_axis(std::size_t from, std::size_t to);
  bool move_visible_axis(std::size_t from, std::size_t to);

  const AxisSettings& settings(AxisId id) const { return settings_[index_of(id)]; }
  void set_auto_range(AxisId id, double pad = 0.05);
  // Error (settings unchanged) unless min < max, both finite, and min > 0 on a log axis.
  Status set_fixed_range(AxisId id, double min, double max);
  // Error (unchanged) for log on a toggle / categorical axis or on a fixed range with min <= 0.
  Status set_scale(AxisId id, Scale scale);
  void set_inverted(AxisId id, bool inverted);
  void reset_axes();  // default visibility, order and settings

  // The range the axis spans now (auto: from the current lines).
  AxisRange range(AxisId id) const;
  AxisPosition position(AxisId id, std::optional<double> value) const;
  // Position in [0, 1] (0 = bottom), or nullopt when the value sits in a band.
  std::optional<float> normalised(AxisId id, std::optional<double> value) const;
  std::vector<Tick> ticks(AxisId id, int target_count = 5) const;

  // --- colour
  void set_colour_mode(ColourMode mode) { colour_mode_ = mode; }
  ColourMode colour_mode() const { return colour_mode_; }
  // One colour per line of lines() (refinement passes: kRefinementColour).
  std::vector<Rgba> line_colours() const;

  // --- brushes (data units); brushes on hidden axes are kept but do not select
  void add_brush(AxisId id, const Brush& brush);
  // [t0, t1] along the axis (see brush_from_normalised), through its current range.
  void add_brush_normalised(AxisId id, double t0, double t1);
  bool remove_brush(AxisId id, std::size_t index);
  void clear_brushes(AxisId id);
  void clear_brushes();
  const std::vector<Brush>& brushes(AxisId id) const { return brushes_[index_of(id)]; }
  // Whether a visible axis has a brush. Without one every line is selected.
  bool has_active_brushes() const;
  // On every visible brushed axis, the line's value is in one of its brushes.
  bool is_selected(const PcpLine& line) const;
  // The selected lines, newest frame first, then by node.
  // With `limit`, only the newest `limit` of them (a list to show at 1e5 rows).
  std::vector<SelectedFrame> selected_frames(std::size_t limit = static_cast<std::size_t>(-1)) const;
  std::size_t selected_count() const;

  // --- geometry
  // One poly-line per line of lines() (same order), a point on every visible
  // axis: axes evenly spaced in x (a single one in the middle), y from the
  // axis position with the bands beyond the axis ends.
  std::vector<PolylineGeometry> layout(float width, float height, const Margins& margins = {}) const;
  // The same into `out`, reusing its buffers: a view that keeps one vector
  // across frames redraws without allocating (what keeps a redraw in
  // microseconds when the heap would otherwise grow and shrink every frame).
  void layout_into(std::vector<PolylineGeometry>& out, float width, float height,
                   const Margins& margins = {}) const;
  std::vector<AxisGeometry> axes_layout(float width, float height, const Margins& margins = {},
                                        int target_ticks = 5) const;

  // --- change counters, for views that cache what they derive (density,
  // bands): revision() changes with the lines, ranges or any axis setting,
  // visibility and order included; brush_revision() with the brushes and
  // whatever makes them select differently (axis visibility, ranges).
  std::uint64_t revision() const { return revision_; }
  std::uint64_t brush_revision() const { return brush_revision_ + revision_; }

 private:
  struct Frame;  // the plot rectangle of a layout
  Frame frame(float width, float height, const Margins& margins) const;
  void invalidate() const;
  void ensure_ranges() const;
  std::size_t node_for(const std::string& id);

  PcpHistory history_;
  bool holding_ = false;
  std::vector<HistoryEntry> held_;
  std::vector<std::string> node_ids_;
  Aggregation aggregation_ = Aggregation::PerNode;
  bool show_refinement_ = false;
  ColourMode colour_mode_ = ColourMode::ByNode;
  std::vector<AxisId> order_;
  std::array<AxisSettings, kAxisCount> settings_{};
  std::array<std::vector<Brush>, kAxisCount> brushes_{};

  void touch() { ++revision_; }
  mutable std::uint64_t revision_ = 0;  // invalidate() is const
  std::uint64_t brush_revision_ = 0;

  mutable std::vector<PcpLine> lines_;
  mutable bool lines_dirty_ = true;
  mutable std::array<AxisRange, kAxisCount> ranges_{};
  mutable bool ranges_dirty_ = true;
};

}  // namespace voltune::pcp
