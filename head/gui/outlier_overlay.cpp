#include "head/gui/outlier_overlay.hpp"

#include <cstdio>

#include "head/gui/pcp_view.hpp"
#include "head/gui/preview_view.hpp"

namespace voltune::gui {

void draw_outlier_tiles(ImDrawList* dl, ScreenRect preview, const WallConfig& wall, const pcp::PcpModel& model,
                        const pcp::OutlierReport& report, ScreenRect covered) {
  if (preview.w <= 0.0f || report.outliers.empty()) return;
  const float s = preview.w / static_cast<float>(wall.wall_width);
  const ImU32 colour = to_imgui(kOutlierColour);
  char buf[96];
  for (const ScreenRect& part : subtract(preview, covered)) {
    dl->PushClipRect(ImVec2(part.x, part.y), ImVec2(part.x + part.w, part.y + part.h), true);
    for (const auto& o : report.outliers) {
      if (o.node >= model.node_ids().size()) continue;
      const std::string& id = model.node_ids()[o.node];
      for (const NodeConfig& n : wall.nodes) {
        if (n.id != id) continue;
        const ImVec2 p0(preview.x + static_cast<float>(n.tile.x) * s, preview.y + static_cast<float>(n.tile.y) * s);
        const ImVec2 p1(p0.x + static_cast<float>(n.tile.width) * s, p0.y + static_cast<float>(n.tile.height) * s);
        dl->AddRectFilled(p0, p1, to_imgui(kOutlierColour, 0.25f));
        dl->AddRect(ImVec2(p0.x + 1.5f, p0.y + 1.5f), ImVec2(p1.x - 1.5f, p1.y - 1.5f), colour, 0.0f, 0, 3.0f);
        std::snprintf(buf, sizeof(buf), "%s %.0f ms", id.c_str(), o.median);
        dl->AddText(ImVec2(p0.x + 4.0f, p1.y - ImGui::GetTextLineHeight() - 3.0f), IM_COL32(255, 255, 255, 255), buf);
      }
    }
    dl->PopClipRect();
  }
}

}  // namespace voltune::gui
