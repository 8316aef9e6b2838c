#pragma once
// Where the plot's words go at the size it is drawn: axis names, tick labels
// and band names placed so that no two overlap and none reaches past what can
// be drawn. One pure function that the GUI's view (head/gui/pcp_view.cpp) and
// the wall overlay (overlay_geometry.cpp) both draw from, each measuring text
// in the font it draws with, so what the tests measure is what is drawn.
//
// How it fits words into little room, in this order: axis names staggered in
// up to three rows, then abbreviated ("sampleDist" -> "samDis"), then left
// out; fewer ticks on a short axis, a tick label that would collide left out;
// band names only where a band has room for one. Nothing is rotated (the
// nodes' font has no rotated glyphs).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "head/pcp/model.hpp"

namespace voltune::pcp {

// The font a plot is drawn in: the height of a line and the width of a text.
struct TextMeasure {
  float line_height = 13.0f;
  std::function<float(std::string_view)> width;
};

// A rectangle in the plot's own coordinates (x right, y down, 0 at its top left).
struct LabelArea {
  float x0 = 0.0f, y0 = 0.0f, x1 = 0.0f, y1 = 0.0f;
};

struct LabelBox {
  enum class Role : std::uint8_t { AxisName, Tick, Band };
  Role role = Role::Tick;
  std::size_t axis = 0;  // index into PlotLabels::axes
  std::string text;      // as drawn (possibly abbreviated)
  float x = 0.0f, y = 0.0f, w = 0.0f, h = 0.0f;  // top left and size
};

struct LabelStyle {
  float gap = 3.0f;          // empty pixels kept between two labels side by side
  float tick_length = 4.0f;  // the tick mark, left of its axis
  std::size_t max_name_rows = 3;
};

struct PlotLabels {
  Margins margins;                 // what `axes` were laid out with; lay the lines out with them too
  std::vector<AxisGeometry> axes;  // model.axes_layout(width, height, margins, ticks that fit)
  std::vector<LabelBox> labels;    // no two overlap, all inside the area
  std::size_t name_rows = 1;       // rows the axis names are staggered in
  std::size_t dropped = 0;         // labels left out for lack of room
};

// The axis name as shown: the axis label, " (log)" on a log axis, " ^v" when inverted.
std::string axis_name_text(const AxisGeometry& axis);

// Shorter forms of a label, longest first, the label itself first: each
// word cut to four letters or fewer ("imageFactor" -> "imagFact" -> "imaFac"
// -> "imFa" -> "iF"),
// a single word cut with a dot ("samples" -> "sampl." ... "sa.").
std::vector<std::string> abbreviations(std::string_view label);

// Lays out the model's visible axes in a width x height plot and places
// their labels inside `area` (the part that can be drawn: the window, or the
// plot's rectangle where it lies on the wall).
PlotLabels layout_plot_labels(const PcpModel& model, float width, float height, const TextMeasure& measure,
                              const LabelArea& area, const LabelStyle& style = {});
// The same with the whole plot drawable.
PlotLabels layout_plot_labels(const PcpModel& model, float width, float height, const TextMeasure& measure,
                              const LabelStyle& style = {});

}  // namespace voltune::pcp
