#pragma once
// Drawing the plot at scale with ImGui's draw list: the density bands of
// head/pcp/density.hpp (one translucent quad per occupied bin pair, opacity
// from log(1 + count)), quartile bands across the axes, and one node's
// frames as lines. Geometry comes from the model's axes_layout(); positions
// are relative to the canvas at `origin`.
#include <vector>

#include <imgui.h>

#include "head/pcp/density.hpp"
#include "head/pcp/model.hpp"
#include "head/pcp/node_summary.hpp"

namespace voltune::gui {

// Screen y of axis position t (bands beyond the ends included).
inline float axis_y(const pcp::AxisGeometry& a, double t) {
  return a.y_bottom - static_cast<float>(t) * (a.y_bottom - a.y_top);
}

// Every row's density in a pale blue; with brushes, the rest in grey and the
// selected rows' density over it in amber.
void draw_density(ImDrawList* dl, ImVec2 origin, const std::vector<pcp::AxisGeometry>& axes,
                  const pcp::DensityModel& density, bool brushing);

// The quartile band (q1..q3 filled, the median as a line) of `band` across
// the axes; an axis without a value puts the band in its NaN band.
void draw_band(ImDrawList* dl, ImVec2 origin, const std::vector<pcp::AxisGeometry>& axes, const pcp::PcpModel& model,
               const pcp::Band& band, ImU32 fill, ImU32 median, float thickness);

// Node `node`'s frames in the history as poly-lines; returns the end of the
// newest one (for a label), or the last axis' top when it has none.
ImVec2 draw_node_lines(ImDrawList* dl, ImVec2 origin, const std::vector<pcp::AxisGeometry>& axes,
                       const pcp::PcpModel& model, std::size_t node, ImU32 colour, float thickness);

}  // namespace voltune::gui
