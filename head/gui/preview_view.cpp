#include "head/gui/preview_view.hpp"

#include <algorithm>
#include <cstdio>

#include "head/gui/pcp_view.hpp"
#include "head/pcp/colour.hpp"

namespace voltune::gui {

void draw_overlays_clipped(ImDrawList* dl, ScreenRect rect, const WallLink& link, const ViewSettings& view);

ScreenRect fit_preview(const WallConfig& wall, ScreenRect area) {
  if (wall.wall_width == 0 || wall.wall_height == 0 || area.w <= 0.0f || area.h <= 0.0f) return {area.x, area.y, 0, 0};
  const float aspect = static_cast<float>(wall.wall_width) / static_cast<float>(wall.wall_height);
  float w = area.w, h = area.w / aspect;
  if (h > area.h) {
    h = area.h;
    w = h * aspect;
  }
  return {area.x + (area.w - w) * 0.5f, area.y, w, h};
}

std::vector<ScreenRect> subtract(ScreenRect r, ScreenRect hole) {
  const float hx0 = std::max(r.x, hole.x), hy0 = std::max(r.y, hole.y);
  const float hx1 = std::min(r.x + r.w, hole.x + hole.w), hy1 = std::min(r.y + r.h, hole.y + hole.h);
  if (hole.w <= 0.0f || hole.h <= 0.0f || hx1 <= hx0 || hy1 <= hy0) return {r};
  std::vector<ScreenRect> out;
  const auto add = [&](float x0, float y0, float x1, float y1) {
    if (x1 > x0 && y1 > y0) out.push_back({x0, y0, x1 - x0, y1 - y0});
  };
  add(r.x, r.y, r.x + r.w, hy0);                // above the hole
  add(r.x, hy1, r.x + r.w, r.y + r.h);          // below
  add(r.x, hy0, hx0, hy1);                      // left of it
  add(hx1, hy0, r.x + r.w, hy1);                // right of it
  return out;
}

void draw_preview_overlays(ImDrawList* dl, ScreenRect rect, const WallLink& link, const ViewSettings& view,
                           ScreenRect covered) {
  if (rect.w <= 0.0f || rect.h <= 0.0f) return;
  // The overlays belong to the picture: where a window without a background
  // (the plot) covers it, they are clipped away.
  for (const ScreenRect& part : subtract(rect, covered)) {
    dl->PushClipRect(ImVec2(part.x, part.y), ImVec2(part.x + part.w, part.y + part.h), true);
    draw_overlays_clipped(dl, rect, link, view);
    dl->PopClipRect();
  }
}

void draw_overlays_clipped(ImDrawList* dl, ScreenRect rect, const WallLink& link, const ViewSettings& view) {
  const WallConfig& wall = link.wall();
  const float s = rect.w / static_cast<float>(wall.wall_width);
  const float text_h = ImGui::GetTextLineHeight();
  if (link.preview().tiles_added == 0) {
    const char* msg = "waiting for the first tiles of the wall ...";
    const ImVec2 ts = ImGui::CalcTextSize(msg);
    dl->AddRect(ImVec2(rect.x, rect.y), ImVec2(rect.x + rect.w, rect.y + rect.h), IM_COL32(90, 90, 100, 255));
    dl->AddText(ImVec2(rect.x + (rect.w - ts.x) * 0.5f, rect.y + (rect.h - ts.y) * 0.5f), IM_COL32(200, 200, 200, 255),
                msg);
  }
  char buf[96];
  for (std::size_t i = 0; i < wall.nodes.size(); ++i) {
    const NodeConfig& n = wall.nodes[i];
    const ImVec2 p0(rect.x + static_cast<float>(n.tile.x) * s, rect.y + static_cast<float>(n.tile.y) * s);
    const ImVec2 p1(p0.x + static_cast<float>(n.tile.width) * s, p0.y + static_cast<float>(n.tile.height) * s);
    const ImU32 colour = to_imgui(pcp::node_colour(i));
    if (view.blend_zones) {
      const ImU32 zone = IM_COL32(255, 255, 255, 45);
      const float l = static_cast<float>(n.blend.left) * s, r = static_cast<float>(n.blend.right) * s;
      const float t = static_cast<float>(n.blend.top) * s, b = static_cast<float>(n.blend.bottom) * s;
      if (l > 0) dl->AddRectFilled(p0, ImVec2(p0.x + l, p1.y), zone);
      if (r > 0) dl->AddRectFilled(ImVec2(p1.x - r, p0.y), p1, zone);
      if (t > 0) dl->AddRectFilled(p0, ImVec2(p1.x, p0.y + t), zone);
      if (b > 0) dl->AddRectFilled(ImVec2(p0.x, p1.y - b), p1, zone);
    }
    if (view.tile_borders) {
      dl->AddRect(p0, p1, view.node_colours ? colour : IM_COL32(230, 230, 230, 200), 0.0f, ImDrawFlags_None, 1.5f);
    }
    const NodeView& nv = link.nodes()[i];
    if (view.node_colours) {
      dl->AddRectFilled(p0, ImVec2(p1.x, p0.y + 4.0f), colour);
      const ImVec2 ts = ImGui::CalcTextSize(n.id.c_str());
      dl->AddRectFilled(ImVec2(p0.x + 3.0f, p0.y + 6.0f), ImVec2(p0.x + 7.0f + ts.x, p0.y + 6.0f + text_h),
                        IM_COL32(0, 0, 0, 150));
      dl->AddText(ImVec2(p0.x + 5.0f, p0.y + 6.0f), colour, n.id.c_str());
    }
    const char* status = nullptr;
    ImU32 status_colour = IM_COL32(255, 255, 255, 255);
    if (!nv.joined) {
      status = "waiting for node";
      status_colour = IM_COL32(200, 200, 200, 255);
      dl->AddRectFilled(p0, p1, IM_COL32(0, 0, 0, 110));
    } else if (!nv.live) {
      std::snprintf(buf, sizeof(buf), "LOST (%llu x)", static_cast<unsigned long long>(nv.times_lost));
      status = buf;
      status_colour = IM_COL32(255, 90, 90, 255);
      dl->AddRectFilled(p0, p1, IM_COL32(120, 0, 0, 110));
    } else if (nv.slow) {
      std::snprintf(buf, sizeof(buf), "slow: %.0f ms", nv.frame_ms);
      status = buf;
      status_colour = IM_COL32(255, 180, 60, 255);
      dl->AddRect(p0, p1, status_colour, 0.0f, ImDrawFlags_None, 3.0f);
    }
    if (status != nullptr) {
      const ImVec2 ts = ImGui::CalcTextSize(status);
      const ImVec2 at(p0.x + (p1.x - p0.x - ts.x) * 0.5f, p0.y + (p1.y - p0.y - ts.y) * 0.5f);
      dl->AddRectFilled(ImVec2(at.x - 3.0f, at.y - 2.0f), ImVec2(at.x + ts.x + 3.0f, at.y + ts.y + 2.0f),
                        IM_COL32(0, 0, 0, 170));
      dl->AddText(at, status_colour, status);
    }
  }
}

}  // namespace voltune::gui
