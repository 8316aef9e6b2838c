#include "head/gui/panels.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <imgui.h>

#include "common/transfer_function.hpp"
#include "head/gui/pcp_view.hpp"

namespace voltune::gui {

namespace {

void optional_value(const char* fmt, const std::optional<double>& v) {
  if (!v) {
    ImGui::TextUnformatted("-");
  } else if (std::isinf(*v)) {
    ImGui::TextUnformatted(*v > 0 ? "+inf" : "-inf");
  } else {
    ImGui::Text(fmt, *v);
  }
}

// One widget per parameter the table puts in the GUI, named by its key (the
// name it has everywhere), its description as the tooltip, greyed out while
// the switch it depends on is off. True when the user changed it.
bool param_widget(const ParamRow& row, RenderParams& p) {
  const std::string name(row.key);
  const ParamRow* gate = row.gui_enabled_by.empty() ? nullptr : find_param(row.gui_enabled_by);
  ImGui::BeginDisabled(gate != nullptr && !toggle_state(*gate, p));
  bool changed = false;
  switch (row.kind) {
    case ParamKind::Bool: {
      bool on = row.get(p, 0) != 0.0;
      if ((changed = ImGui::Checkbox(name.c_str(), &on))) row.set(p, 0, on ? 1.0 : 0.0);
      break;
    }
    case ParamKind::Number: {
      float v = static_cast<float>(row.get(p, 0));
      const ImGuiSliderFlags flags = row.gui_log ? ImGuiSliderFlags_Logarithmic : ImGuiSliderFlags_None;
      if ((changed = ImGui::SliderFloat(name.c_str(), &v, static_cast<float>(row.gui_lo), static_cast<float>(row.gui_hi),
                                        "%.3g", flags))) {
        row.set(p, 0, std::clamp(static_cast<double>(v), row.lo, row.hi));
      }
      break;
    }
    case ParamKind::Unsigned: {
      int v = static_cast<int>(row.get(p, 0));
      if ((changed = ImGui::SliderInt(name.c_str(), &v, static_cast<int>(row.gui_lo), static_cast<int>(row.gui_hi)))) {
        row.set(p, 0, std::clamp(static_cast<double>(v), row.lo, row.hi));
      }
      break;
    }
    case ParamKind::Choice: {
      int v = static_cast<int>(row.get(p, 0));
      std::vector<const char*> names;
      for (const auto c : row.choices) names.push_back(c.data());
      if ((changed = ImGui::Combo(name.c_str(), &v, names.data(), static_cast<int>(names.size())))) row.set(p, 0, v);
      break;
    }
    case ParamKind::Colour: {
      float c[3] = {static_cast<float>(row.get(p, 0)), static_cast<float>(row.get(p, 1)), static_cast<float>(row.get(p, 2))};
      if ((changed = ImGui::ColorEdit3(name.c_str(), c))) {
        for (int i = 0; i < 3; ++i) row.set(p, i, std::clamp(static_cast<double>(c[i]), row.lo, row.hi));
      }
      break;
    }
  }
  ImGui::EndDisabled();
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
    const std::string tip = std::string(row.label) + (row.unit.empty() ? "" : " (" + std::string(row.unit) + ")");
    ImGui::SetTooltip("%s", tip.c_str());
  }
  return changed;
}

}  // namespace

ParameterRequest parameter_panel(RenderParams& p, const WallLink& link) {
  ParameterRequest req;
  for (const auto& row : render_param_table()) {
    if (row.in_gui()) req.params_changed |= param_widget(row, p);
  }
  // The transfer function has a section of its own (tf_editor_panel.hpp).

  req.capture_reference = ImGui::Button("capture reference");
  ImGui::SameLine();
  req.clear_measurements = ImGui::Button("clear references");
  if (const auto f = link.reference_frame()) {
    const std::size_t n = link.wall().nodes.size();
    const std::size_t ready = link.nodes_with_reference();
    const std::size_t pending = link.nodes_reference_pending();
    char overlay[128];
    if (pending > 0) {  // after a TF edit: the new TF's reference is on its way, not missing
      std::snprintf(overlay, sizeof(overlay), "quality: %zu/%zu nodes, reference pending on %zu", ready, n, pending);
    } else {
      std::snprintf(overlay, sizeof(overlay), "quality: %zu/%zu nodes (ref. frame %llu)", ready, n,
                    static_cast<unsigned long long>(*f));
    }
    ImGui::ProgressBar(n > 0 ? static_cast<float>(ready) / static_cast<float>(n) : 0.0f, ImVec2(-1.0f, 0.0f), overlay);
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip("Nodes whose latest record has PSNR / MS-SSIM against a reference. The nodes render\n"
                        "the reference after the command; after a TF edit of the captured view they render\n"
                        "the new TF's reference in the background (reference pending). A new view or\n"
                        "setting needs a new capture.");
    }
  }
  return req;
}

std::optional<CameraPose> bookmark_panel(Bookmarks& bookmarks, BookmarkPanelState& state, const CameraPose& current) {
  std::optional<CameraPose> recalled;
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.6f);
  const bool enter = ImGui::InputTextWithHint("##bookmark_name", "name of this view", state.name, sizeof(state.name),
                                              ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  bool changed = false;
  if (ImGui::Button("save view") || enter) {
    bookmarks.save(state.name, current);
    state.name[0] = '\0';
    changed = true;
  }
  std::optional<std::size_t> remove;
  for (std::size_t i = 0; i < bookmarks.list().size(); ++i) {
    const Bookmark& b = bookmarks.list()[i];
    ImGui::PushID(static_cast<int>(i));
    if (ImGui::SmallButton("go")) recalled = b.pose;
    ImGui::SameLine();
    if (ImGui::SmallButton("x")) remove = i;
    ImGui::SameLine();
    ImGui::Text("%s  (%.0f, %.0f, %.2f)", b.name.c_str(), b.pose.orbit.azimuth, b.pose.orbit.elevation,
                b.pose.orbit.distance);
    ImGui::PopID();
  }
  if (remove) {
    bookmarks.remove(*remove);
    changed = true;
  }
  if (changed && !state.path.empty()) {
    auto s = bookmarks.write(state.path);
    state.status = s ? "saved to " + state.path : s.error().message;
  }
  if (!state.status.empty()) ImGui::TextDisabled("%s", state.status.c_str());
  return recalled;
}

void node_panel(const WallLink& link) {
  // How far the wall's messages can be trusted (docs/wall.md, security).
  if (link.wall().head.curve) {
    ImGui::TextColored(ImVec4(0.5f, 0.9f, 0.5f, 1.0f), "CURVE: nodes authenticated, traffic encrypted");
  } else if (runs_insecure(link.wall())) {
    ImGui::TextColored(ImVec4(1.0f, 0.35f, 0.35f, 1.0f), "INSECURE: beyond loopback without CURVE keys (--insecure)");
  } else {
    ImGui::TextDisabled("loopback only, no CURVE keys");
  }
  const ImGuiTableFlags flags = ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit;
  if (ImGui::BeginTable("nodes", 5, flags)) {
    ImGui::TableSetupColumn("node");
    ImGui::TableSetupColumn("state");
    ImGui::TableSetupColumn("frame ms");
    ImGui::TableSetupColumn("kernel ms");
    ImGui::TableSetupColumn("PSNR");
    ImGui::TableHeadersRow();
    for (std::size_t i = 0; i < link.nodes().size(); ++i) {
      const NodeView& n = link.nodes()[i];
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(to_imgui(pcp::node_colour(i))), "%s", n.id.c_str());
      if (ImGui::IsItemHovered()) {
        ImGui::BeginTooltip();
        ImGui::Text("device: %s", n.device.empty() ? "?" : n.device.c_str());
        ImGui::Text("variant: %s", n.variant.empty() ? "?" : n.variant.c_str());
        ImGui::Text("last record: frame %llu, last preview: frame %llu",
                    static_cast<unsigned long long>(n.last_record_frame),
                    static_cast<unsigned long long>(n.last_preview_frame));
        ImGui::Text("lost %llu times, %llu messages rejected", static_cast<unsigned long long>(n.times_lost),
                    static_cast<unsigned long long>(n.rejected));
        if (!n.last_error.empty()) ImGui::Text("last error: %s", n.last_error.c_str());
        ImGui::EndTooltip();
      }
      ImGui::TableNextColumn();
      if (!n.joined) {
        ImGui::TextDisabled("waiting");
      } else if (!n.live) {
        ImGui::TextColored(ImVec4(1.0f, 0.35f, 0.35f, 1.0f), "LOST");
      } else if (n.slow) {
        ImGui::TextColored(ImVec4(1.0f, 0.7f, 0.2f, 1.0f), "slow");
      } else if (n.refine_passes) {  // refinement at rest: the pass of its latest record
        ImGui::TextColored(ImVec4(0.5f, 0.75f, 1.0f, 1.0f), "refine %llu/%llu",
                           static_cast<unsigned long long>(*n.refine_pass + 1),
                           static_cast<unsigned long long>(*n.refine_passes));
      } else {
        ImGui::TextColored(ImVec4(0.5f, 0.9f, 0.5f, 1.0f), "live");
      }
      ImGui::TableNextColumn();
      ImGui::Text("%.1f", n.frame_ms);
      ImGui::TableNextColumn();
      optional_value("%.1f", n.time_ms);
      ImGui::TableNextColumn();
      optional_value("%.1f", n.psnr);
    }
    ImGui::EndTable();
  }
  // The shader variant each node runs (one line when they all agree).
  bool same = true;
  for (const auto& n : link.nodes()) same = same && n.variant == link.nodes().front().variant;
  if (same && !link.nodes().empty()) {
    ImGui::TextWrapped("variant (every node): %s",
                       link.nodes().front().variant.empty() ? "(no record yet)" : link.nodes().front().variant.c_str());
  } else {
    ImGui::TextUnformatted("variant per node:");
    for (const auto& n : link.nodes()) {
      ImGui::BulletText("%s: %s", n.id.c_str(), n.variant.empty() ? "(no record yet)" : n.variant.c_str());
    }
  }
  if (ImGui::TreeNode("events")) {
    const auto& ev = link.events();
    for (auto it = ev.rbegin(); it != ev.rend() && it - ev.rbegin() < 30; ++it) ImGui::TextWrapped("%s", it->c_str());
    ImGui::TreePop();
  }
}

PlotRequest plot_panel(pcp::PcpModel& model, ViewSettings& view) {
  PlotRequest req;
  ImGui::Checkbox("show plot", &view.show_plot);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(100.0f);
  ImGui::SliderFloat("opacity", &view.plot_alpha, 0.2f, 1.0f, "%.2f");
  int history = static_cast<int>(model.history_frames());
  if (ImGui::SliderInt("frames per node", &history, 1, 200)) model.set_history_frames(static_cast<std::size_t>(history));
  ImGui::SameLine();
  req.clear_history = ImGui::Button("clear");
  int agg = model.aggregation() == pcp::Aggregation::PerNode ? 0 : 1;
  if (ImGui::RadioButton("per node", &agg, 0)) model.set_aggregation(pcp::Aggregation::PerNode);
  ImGui::SameLine();
  if (ImGui::RadioButton("whole wall", &agg, 1)) model.set_aggregation(pcp::Aggregation::Global);
  int colour = model.colour_mode() == pcp::ColourMode::ByNode ? 0 : 1;
  if (ImGui::RadioButton("colour by node", &colour, 0)) model.set_colour_mode(pcp::ColourMode::ByNode);
  ImGui::SameLine();
  if (ImGui::RadioButton("chronological", &colour, 1)) model.set_colour_mode(pcp::ColourMode::Chronological);
  bool refinement = model.show_refinement();
  if (ImGui::Checkbox("refinement passes", &refinement)) model.set_show_refinement(refinement);
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("the passes a held budget refines at rest, in slate under your own frames (hidden: only yours)");
  }
  req.export_png = ImGui::Button("export plot PNG");
  ImGui::SameLine();
  req.export_csv = ImGui::Button("export selected CSV");
  if (ImGui::Button("clear all brushes")) model.clear_brushes();
  ImGui::SameLine();
  if (ImGui::Button("reset axes")) model.reset_axes();
  if (ImGui::TreeNode("axes")) {
    for (const auto& def : pcp::axis_defs()) {
      bool on = model.visible(def.id);
      const std::string label(def.label);
      if (ImGui::Checkbox(label.c_str(), &on)) model.set_visible(def.id, on);
    }
    ImGui::TreePop();
  }
  ImGui::Separator();
  ImGui::TextUnformatted("wall preview overlays");
  ImGui::Checkbox("tile borders", &view.tile_borders);
  ImGui::SameLine();
  ImGui::Checkbox("blend zones", &view.blend_zones);
  ImGui::SameLine();
  ImGui::Checkbox("node colours", &view.node_colours);
  return req;
}

std::optional<pcp::SelectedFrame> selection_panel(const std::vector<pcp::SelectedFrame>& selected, bool brushing) {
  std::optional<pcp::SelectedFrame> go;
  ImGui::Text("%zu %s", selected.size(), brushing ? "frames selected by the brushes" : "frames (no brush: all)");
  const ImGuiTableFlags flags = ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY |
                                ImGuiTableFlags_SizingFixedFit;
  if (ImGui::BeginTable("selected", 9, flags, ImVec2(0.0f, ImGui::GetContentRegionAvail().y))) {
    ImGui::TableSetupScrollFreeze(0, 1);
    for (const char* h : {"", "node", "frame", "sampleDist", "imgF", "ERT/ESS/ad/sh", "kernel ms", "frame ms", "PSNR"}) {
      ImGui::TableSetupColumn(h);
    }
    ImGui::TableHeadersRow();
    ImGuiListClipper clipper;
    clipper.Begin(static_cast<int>(selected.size()));
    while (clipper.Step()) {
      for (int row = clipper.DisplayStart; row < clipper.DisplayEnd; ++row) {
        const auto& s = selected[static_cast<std::size_t>(row)];
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::PushID(row);
        if (ImGui::SmallButton("go back")) go = s;
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("Render with this frame's parameters and camera again");
        ImGui::PopID();
        ImGui::TableNextColumn();
        if (s.node == pcp::kNoNode) {
          ImGui::Text("wall (%zu)%s", s.node_count, s.mixed ? " mixed" : "");
        } else {
          ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(to_imgui(pcp::node_colour(s.node))), "%s", s.node_id.c_str());
        }
        ImGui::TableNextColumn();
        ImGui::Text("%llu", static_cast<unsigned long long>(s.frame_id));
        ImGui::TableNextColumn();
        ImGui::Text("%.3g", s.params.sample_dist);
        ImGui::TableNextColumn();
        ImGui::Text("%.3g", s.params.image_factor);
        ImGui::TableNextColumn();
        ImGui::Text("%s/%s/%s/%s", s.params.ert ? "on" : "off", s.params.ess ? "on" : "off",
                    s.params.adaptive ? "on" : "off", s.params.shading ? "on" : "off");
        ImGui::TableNextColumn();
        optional_value("%.2f", s.time_ms);
        ImGui::TableNextColumn();
        optional_value("%.1f", s.frame_ms);
        ImGui::TableNextColumn();
        optional_value("%.2f", s.psnr);
      }
    }
    ImGui::EndTable();
  }
  return go;
}

}  // namespace voltune::gui
