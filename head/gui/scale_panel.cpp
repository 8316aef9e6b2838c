#include "head/gui/scale_panel.hpp"

#include <cmath>

#include <imgui.h>

namespace voltune::gui {

void scale_panel(pcp::PcpModel& model, PlotExtras& extras, pcp::OutlierRule& rule, const pcp::PlotSummary& summary,
                 const PcpView& view) {
  int mode = static_cast<int>(extras.density);
  ImGui::TextUnformatted("density");
  ImGui::SameLine();
  if (ImGui::RadioButton("auto", &mode, 0)) extras.density = DensityMode::Auto;
  ImGui::SameLine();
  if (ImGui::RadioButton("on", &mode, 1)) extras.density = DensityMode::On;
  ImGui::SameLine();
  if (ImGui::RadioButton("off (lines)", &mode, 2)) extras.density = DensityMode::Off;
  int above = static_cast<int>(extras.density_above);
  ImGui::BeginDisabled(extras.density != DensityMode::Auto);
  ImGui::SetNextItemWidth(140.0f);
  if (ImGui::SliderInt("auto above (lines)", &above, 100, 20000, "%d", ImGuiSliderFlags_Logarithmic)) {
    extras.density_above = static_cast<std::size_t>(above);
  }
  ImGui::EndDisabled();
  const pcp::DensityModel& d = view.density();
  if (view.density_shown()) {
    ImGui::TextDisabled("%zu rows, %zu selected; %zu x %zu bins per axis pair; binned in %.2f ms, selection %.2f ms",
                        d.rows(), d.selected_rows(), d.bins(), d.bins(), d.last_bin_ms(), d.last_select_ms());
  } else {
    ImGui::TextDisabled("%zu lines drawn as lines", view.lines_drawn());
  }
  ImGui::Checkbox("bands: the wall's and the outlier nodes' (median, IQR)", &extras.bands);

  ImGui::Separator();
  const pcp::OutlierReport& r = summary.outliers();
  int metric = rule.metric == pcp::AxisId::FrameMs ? 1 : 0;
  ImGui::TextUnformatted("outliers by");
  ImGui::SameLine();
  if (ImGui::RadioButton("time_ms", &metric, 0)) rule.metric = pcp::AxisId::TimeMs;
  ImGui::SameLine();
  if (ImGui::RadioButton("frame_ms", &metric, 1)) rule.metric = pcp::AxisId::FrameMs;
  float k = static_cast<float>(rule.k);
  ImGui::SetNextItemWidth(120.0f);
  if (ImGui::SliderFloat("k (MADs)", &k, 1.0f, 10.0f, "%.1f")) rule.k = k;
  ImGui::SameLine();
  ImGui::Checkbox("both sides", &rule.both_sides);
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("A node is far off when the median of its frames' %s is beyond the wall's median\n"
                      "(median of the node medians) +- k x max(1.4826 MAD, %.0f %% of the median).\n"
                      "Both sides: fast nodes too (often tiles the volume misses).",
                      rule.metric == pcp::AxisId::FrameMs ? "frame_ms" : "time_ms", rule.min_rel * 100.0);
  }
  if (std::isfinite(r.wall_median)) {
    ImGui::TextDisabled("wall median %.2f ms over %zu nodes, MAD %.2f, slow above %.2f ms", r.wall_median, r.nodes,
                        r.mad, r.high);
  } else {
    ImGui::TextDisabled("no node has a value yet");
  }
  if (r.outliers.empty()) {
    ImGui::TextUnformatted("no node far off the wall's median");
    return;
  }
  const ImGuiTableFlags flags = ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit;
  if (!ImGui::BeginTable("outliers", 5, flags)) return;
  for (const char* h : {"node", "median ms", "x wall", "MADs", ""}) ImGui::TableSetupColumn(h);
  ImGui::TableHeadersRow();
  for (const auto& o : r.outliers) {
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    const std::string id = o.node < model.node_ids().size() ? model.node_ids()[o.node] : "?";
    ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(to_imgui(kOutlierColour)), "%s%s", id.c_str(), o.slow ? "" : " (fast)");
    ImGui::TableNextColumn();
    ImGui::Text("%.2f", o.median);
    ImGui::TableNextColumn();
    ImGui::Text("%.2f", o.ratio);
    ImGui::TableNextColumn();
    ImGui::Text("%.1f", o.score);
    ImGui::TableNextColumn();
    ImGui::PushID(static_cast<int>(o.node));
    if (ImGui::SmallButton("select")) {
      // Its frames: a brush on the node axis around its index (the Selected frames list shows them).
      const double i = static_cast<double>(o.node);
      model.clear_brushes(pcp::AxisId::Node);
      model.add_brush(pcp::AxisId::Node, {i - 0.25, i + 0.25});
    }
    ImGui::PopID();
  }
  ImGui::EndTable();
}

}  // namespace voltune::gui
