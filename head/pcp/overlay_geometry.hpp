#pragma once
// The plot as the wall's nodes draw it (issue 16): the model's lines, axes,
// ticks and labels laid out in a rectangle of the wall and turned into a
// PlotOverlay (common/plot_overlay.hpp). The same layout the GUI draws, so the
// wall and the head's window show one plot.
#include <cstdint>

#include "common/plot_overlay.hpp"
#include "head/pcp/label_layout.hpp"
#include "head/pcp/model.hpp"

namespace voltune::pcp {

struct OverlayPlacement {
  std::int32_t x = 0, y = 0;            // wall pixels
  std::uint32_t width = 1760, height = 1000;  // the paper's plot on its 10800x4096 wall
  double opacity = 0.85;
  bool visible = true;
  // The wall's size: labels stay on the part of the rectangle that is on the
  // wall. 0 = unknown (the whole rectangle).
  std::uint32_t wall_width = 0, wall_height = 0;
};

// The paper's 1760x1000 at the left of a 10800x4096 wall, scaled to this
// wall's height (kept at least 320x180), vertically centred.
OverlayPlacement default_placement(std::uint32_t wall_width, std::uint32_t wall_height);

// The text scale of a plot `height` wall pixels tall: 1 up to 539 px, then one
// more per 360 px (the paper's 1000 px: 3), at most 8.
std::uint8_t overlay_text_scale(std::uint32_t height);
// The part of the placement's rectangle on the wall, in the rectangle's own pixels.
LabelArea overlay_label_area(const OverlayPlacement& placement);
// The labels as the wall draws them: laid out (label_layout.hpp) in the
// nodes' font at overlay_text_scale.
PlotLabels overlay_labels(const PcpModel& model, const OverlayPlacement& placement);

PlotOverlay make_plot_overlay(const PcpModel& model, const OverlayPlacement& placement);

}  // namespace voltune::pcp
