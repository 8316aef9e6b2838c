#pragma once
// Draws the parallel-coordinates model (head/pcp_model.hpp) with ImGui's draw
// list and turns the mouse into model calls:
//   drag along an axis      adds a brush (several per axis OR together)
//   click on an axis        clears that axis' brushes
//   drag an axis' label     moves the axis (drop it where it should go)
//   right-click an axis     menu: linear / log, invert, auto or fixed range,
//                           brushes, hide
// Outlier bands sit beyond the axis ends (above: > max, +inf; below: < min,
// -inf, then NaN / absent at the very bottom) and can be brushed like the axis.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <imgui.h>

#include "head/gui/gui_renderer.hpp"
#include "head/pcp/density.hpp"
#include "head/pcp/model.hpp"
#include "head/pcp/plot_summary.hpp"

namespace voltune::gui {

struct PcpViewStyle {
  float selected_thickness = 2.0f;  // integer widths take ImGui's textured-line path: 2 triangles a segment
  float unselected_thickness = 1.0f;
  float unselected_alpha = 0.16f;
};

// The plot at scale (docs/gui.md, "Readable at scale"): density instead of
// lines above a number of rows, and the wall's and the outlier nodes' bands.
enum class DensityMode { Auto, On, Off };
struct PlotExtras {
  DensityMode density = DensityMode::Auto;
  std::size_t density_above = 1000;   // Auto: density when the plot has more lines than this
  bool bands = true;                  // the wall's band, the outliers' bands and lines
  const pcp::PlotSummary* summary = nullptr;  // outliers and bands (up to date)
  bool wants_density(std::size_t lines) const {
    return density == DensityMode::On || (density == DensityMode::Auto && lines > density_above);
  }
};
inline constexpr pcp::Rgba kOutlierColour{1.0f, 0.22f, 0.16f, 1.0f};

class PcpView {
 public:
  // Draws into the rest of the current window's content region; returns the
  // milliseconds spent laying out and building the draw lists. With
  // `layered`, the poly-lines (and the outlier bands under them) go to a
  // draw list of their own, rebuilt only when they change (line_layer()),
  // for a renderer that keeps them as a picture: on lavapipe the lines are
  // the plot's dearest part and change only when records arrive or the user
  // touches the plot. The rest (axes, ticks, labels, brushes) goes to the
  // window as usual, on top.
  double draw(pcp::PcpModel& model, const PcpViewStyle& style = {}, bool layered = false,
              const PlotExtras& extras = {});
  // The line layer of the last layered draw() and what it shows (a key that
  // changes whenever its content does).
  const ImDrawList* line_layer() const { return layer_.get(); }
  std::uint64_t line_layer_key() const { return layer_key_; }
  std::uint64_t layer_rebuilds() const { return layer_rebuilds_; }
  // The legend line (node colours or the chronological ramp).
  static void legend(const pcp::PcpModel& model);
  // The canvas of the last draw(), in window coordinates.
  ScreenRect canvas() const { return canvas_; }
  double last_ms() const { return last_ms_; }
  std::size_t lines_drawn() const { return rows_shown_; }
  bool density_shown() const { return density_shown_; }
  // Labels of the last draw(): drawn, and left out for lack of room.
  std::size_t labels_shown() const { return labels_shown_; }
  std::size_t labels_dropped() const { return labels_dropped_; }
  const pcp::DensityModel& density() const { return density_; }

 private:
  int axis_at(float x) const;  // index into axes_ within a few pixels, or -1
  void axis_menu(pcp::PcpModel& model);

  void draw_extras(ImDrawList* target, ImVec2 origin, const pcp::PcpModel& model, const PlotExtras& extras);

  std::vector<pcp::PolylineGeometry> lines_;  // reused frame after frame
  // What lines_ was laid out for: re-laid only when one of these changes.
  struct LayoutKey {
    std::uint64_t revision = ~0ull, brushes = ~0ull;
    int colour = -1;
    float w = 0.0f, h = 0.0f, left = 0.0f, right = 0.0f, top = 0.0f, bottom = 0.0f;
    bool operator==(const LayoutKey&) const = default;
  } layout_key_;
  pcp::DensityModel density_;
  std::size_t rows_shown_ = 0;
  bool density_shown_ = false;
  std::size_t labels_shown_ = 0, labels_dropped_ = 0;
  std::vector<pcp::AxisGeometry> axes_;
  std::vector<ImVec2> points_;
  ScreenRect canvas_;
  double last_ms_ = 0.0;

  enum class Drag { None, Brush, Move } drag_ = Drag::None;
  int drag_axis_ = -1;
  float drag_y0_ = 0.0f, drag_x0_ = 0.0f;
  std::optional<pcp::AxisId> menu_axis_;
  double fixed_min_ = 0.0, fixed_max_ = 1.0;
  std::string menu_error_;

  std::unique_ptr<ImDrawList> layer_;
  std::uint64_t layer_key_ = 0;
  std::uint64_t layer_rebuilds_ = 0;
};

ImU32 to_imgui(const pcp::Rgba& c, float alpha_scale = 1.0f);

}  // namespace voltune::gui
