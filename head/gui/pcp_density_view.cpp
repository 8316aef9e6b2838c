#include "head/gui/pcp_density_view.hpp"

#include <algorithm>
#include <cmath>

namespace voltune::gui {

namespace {

ImU32 rgba(float r, float g, float b, float a) {
  const auto byte = [](float v) { return static_cast<int>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
  return IM_COL32(byte(r), byte(g), byte(b), byte(a));
}

struct Tint {
  float r, g, b, alpha_lo, alpha_hi;
};

void draw_pairs(ImDrawList* dl, ImVec2 origin, const std::vector<pcp::AxisGeometry>& axes,
                const pcp::DensityModel& d, bool selected, const Tint& tint) {
  const std::size_t bins = d.bins();
  // Screen y of every bin edge on every axis, once.
  std::vector<float> edges(axes.size() * (bins + 1));
  for (std::size_t k = 0; k < axes.size(); ++k)
    for (std::size_t b = 0; b <= bins; ++b) edges[k * (bins + 1) + b] = origin.y + axis_y(axes[k], pcp::density_bin_t_lo(b, bins));
  for (std::size_t k = 0; k + 1 < axes.size() && k < d.pairs(); ++k) {
    const pcp::PairCounts& pc = d.pair(k);
    const auto& counts = selected ? pc.selected : pc.all;
    const std::uint32_t max = selected ? pc.max_selected : pc.max_all;
    if (max == 0) continue;
    const float log_max = std::log1p(static_cast<float>(max));
    const float xa = origin.x + axes[k].x, xb = origin.x + axes[k + 1].x;
    const float* ya = &edges[k * (bins + 1)];
    const float* yb = &edges[(k + 1) * (bins + 1)];
    for (std::size_t i = 0; i < bins; ++i) {
      for (std::size_t j = 0; j < bins; ++j) {
        const std::uint32_t c = counts[i * bins + j];
        if (c == 0) continue;
        const float s = std::log1p(static_cast<float>(c)) / log_max;
        const ImU32 col = rgba(tint.r, tint.g, tint.b, tint.alpha_lo + (tint.alpha_hi - tint.alpha_lo) * s);
        dl->AddQuadFilled(ImVec2(xa, ya[i + 1]), ImVec2(xb, yb[j + 1]), ImVec2(xb, yb[j]), ImVec2(xa, ya[i]), col);
      }
    }
  }
}

}  // namespace

void draw_density(ImDrawList* dl, ImVec2 origin, const std::vector<pcp::AxisGeometry>& axes,
                  const pcp::DensityModel& density, bool brushing) {
  // Adjacent quads share edges: anti-aliased fringes would only double the vertices.
  const ImDrawListFlags flags = dl->Flags;
  dl->Flags &= ~ImDrawListFlags_AntiAliasedFill;
  if (!brushing) {
    draw_pairs(dl, origin, axes, density, false, {0.55f, 0.75f, 1.0f, 0.05f, 0.80f});
  } else {
    draw_pairs(dl, origin, axes, density, false, {0.6f, 0.6f, 0.65f, 0.03f, 0.30f});
    draw_pairs(dl, origin, axes, density, true, {1.0f, 0.78f, 0.30f, 0.10f, 0.90f});
  }
  dl->Flags = flags;
}

void draw_band(ImDrawList* dl, ImVec2 origin, const std::vector<pcp::AxisGeometry>& axes, const pcp::PcpModel& model,
               const pcp::Band& band, ImU32 fill, ImU32 median, float thickness) {
  if (axes.empty() || band.rows == 0) return;
  std::vector<ImVec2> lo(axes.size()), hi(axes.size()), mid(axes.size());
  const auto y_of = [&](const pcp::AxisGeometry& a, double v) {
    return origin.y + axis_y(a, model.position(a.id, std::isnan(v) ? std::nullopt : std::optional<double>(v)).t);
  };
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const pcp::Quartiles& q = band.axes[pcp::index_of(axes[k].id)];
    const float x = origin.x + axes[k].x;
    lo[k] = ImVec2(x, y_of(axes[k], q.q1));
    hi[k] = ImVec2(x, y_of(axes[k], q.q3));
    mid[k] = ImVec2(x, y_of(axes[k], q.median));
  }
  for (std::size_t k = 0; k + 1 < axes.size(); ++k) {
    // A quad per pair, wound the same way whatever the order of q1 and q3 on screen.
    dl->PathLineTo(hi[k]);
    dl->PathLineTo(hi[k + 1]);
    dl->PathLineTo(lo[k + 1]);
    dl->PathLineTo(lo[k]);
    dl->PathFillConvex(fill);
  }
  dl->AddPolyline(mid.data(), static_cast<int>(mid.size()), median, ImDrawFlags_None, thickness);
}

ImVec2 draw_node_lines(ImDrawList* dl, ImVec2 origin, const std::vector<pcp::AxisGeometry>& axes,
                       const pcp::PcpModel& model, std::size_t node, ImU32 colour, float thickness) {
  ImVec2 end = axes.empty() ? origin : ImVec2(origin.x + axes.back().x, origin.y + axes.back().y_top);
  if (axes.size() < 2) return end;
  std::vector<ImVec2> pts(axes.size());
  for (const auto& e : model.history().node_entries(node)) {
    for (std::size_t k = 0; k < axes.size(); ++k) {
      const double v = e.values[pcp::index_of(axes[k].id)];
      const double t = model.position(axes[k].id, std::isnan(v) ? std::nullopt : std::optional<double>(v)).t;
      pts[k] = ImVec2(origin.x + axes[k].x, origin.y + axis_y(axes[k], t));
    }
    dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), colour, ImDrawFlags_None, thickness);
    end = pts.back();
  }
  return end;
}

}  // namespace voltune::gui
