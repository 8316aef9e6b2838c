#include "head/gui/wall_plot_panel.hpp"

#include <algorithm>
#include <cstdint>

#include <imgui.h>

namespace voltune::gui {

void wall_plot_panel(WallPlotControl& c, const WallConfig& wall) {
  bool changed = false;
  ImGui::TextUnformatted("drawn by:");
  for (const NodeConfig& n : wall.nodes) {
    bool on = std::find(c.nodes.begin(), c.nodes.end(), n.id) != c.nodes.end();
    ImGui::SameLine();
    if (ImGui::Checkbox(("##wall_plot_" + n.id).c_str(), &on)) {
      changed = true;
      // Kept in the wall's order, so the list reads like the wall.
      std::vector<std::string> next;
      for (const NodeConfig& m : wall.nodes) {
        const bool was = std::find(c.nodes.begin(), c.nodes.end(), m.id) != c.nodes.end();
        if (m.id == n.id ? on : was) next.push_back(m.id);
      }
      c.nodes = std::move(next);
    }
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s draws its part of the plot", n.id.c_str());
  }
  changed |= ImGui::Checkbox("shown on the wall", &c.shown);
  int rect[4] = {c.placement.x, c.placement.y, static_cast<int>(c.placement.width), static_cast<int>(c.placement.height)};
  if (ImGui::DragInt4("x y w h", rect, 4.0f)) {
    c.placement.x = std::clamp(rect[0], -(1 << 20), 1 << 20);
    c.placement.y = std::clamp(rect[1], -(1 << 20), 1 << 20);
    c.placement.width = static_cast<std::uint32_t>(std::clamp(rect[2], 16, 65536));
    c.placement.height = static_cast<std::uint32_t>(std::clamp(rect[3], 16, 65536));
    changed = true;
  }
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("the plot's rectangle in wall pixels (the wall is %ux%u)", wall.wall_width, wall.wall_height);
  float opacity = static_cast<float>(c.placement.opacity);
  if (ImGui::SliderFloat("opacity##wall_plot", &opacity, 0.0f, 1.0f)) {
    c.placement.opacity = opacity;
    changed = true;
  }
  if (ImGui::Button("paper's size, at the left")) {
    const double opacity_kept = c.placement.opacity;
    c.placement = pcp::default_placement(wall.wall_width, wall.wall_height);
    c.placement.opacity = opacity_kept;
    changed = true;
  }
  if (changed) c.changed = true;
}

}  // namespace voltune::gui
