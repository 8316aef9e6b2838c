#include "head/gui/tf_editor_panel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <imgui.h>

#include "common/transfer_function.hpp"

namespace voltune::gui {

namespace {

constexpr float kPickRadius = 7.0f;  // pixels
constexpr float kPointRadius = 4.5f;

ImU32 colour_of(const glm::dvec4& c, float alpha = 1.0f) {
  return ImGui::ColorConvertFloat4ToU32(
      ImVec4(static_cast<float>(c.r), static_cast<float>(c.g), static_cast<float>(c.b), alpha));
}

// The canvas: histogram, opacity curve, points; mouse edits.
void canvas(TfEditorModel& model, const Histogram& histogram, TfEditorPanelState& state) {
  const float w = std::max(120.0f, ImGui::GetContentRegionAvail().x);
  const float h = 140.0f, strip = 12.0f;
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("##tf_canvas", ImVec2(w, h),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
  const bool hovered = ImGui::IsItemHovered();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p1(p0.x + w, p0.y + h);
  dl->AddRectFilled(p0, p1, IM_COL32(20, 20, 24, 255));
  const auto to_screen = [&](double x, double y) {
    return ImVec2(p0.x + static_cast<float>(x) * w, p0.y + (1.0f - static_cast<float>(y)) * h);
  };

  // The histogram, log scale, behind everything.
  if (!histogram.empty()) {
    const std::vector<float> heights = histogram.log_heights();
    const float bw = w / static_cast<float>(heights.size());
    for (std::size_t i = 0; i < heights.size(); ++i) {
      if (heights[i] <= 0.0f) continue;
      const float x = p0.x + bw * static_cast<float>(i);
      dl->AddRectFilled(ImVec2(x, p1.y - heights[i] * h), ImVec2(x + std::max(1.0f, bw), p1.y),
                        IM_COL32(90, 90, 100, 255));
    }
  } else {
    dl->AddText(ImVec2(p0.x + 6.0f, p0.y + 4.0f), IM_COL32(150, 150, 150, 255), "no histogram");
  }

  // The opacity curve (constant beyond the end points) and the points.
  const auto& pts = model.points();
  std::vector<ImVec2> line;
  line.push_back(to_screen(0.0, pts.front().rgba.a));
  for (const auto& p : pts) line.push_back(to_screen(p.value, p.rgba.a));
  line.push_back(to_screen(1.0, pts.back().rgba.a));
  dl->AddPolyline(line.data(), static_cast<int>(line.size()), IM_COL32(230, 230, 230, 255), 0, 1.5f);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const ImVec2 c = to_screen(pts[i].value, pts[i].rgba.a);
    dl->AddCircleFilled(c, kPointRadius, colour_of(pts[i].rgba));
    const bool sel = model.selected() == i;
    dl->AddCircle(c, sel ? kPointRadius + 2.0f : kPointRadius, sel ? IM_COL32(255, 255, 0, 255) : IM_COL32(255, 255, 255, 200),
                  0, sel ? 2.0f : 1.0f);
  }
  dl->AddRect(p0, p1, IM_COL32(120, 120, 120, 255));

  // Mouse: normalised coordinates.
  const ImVec2 m = ImGui::GetIO().MousePos;
  const double mx = std::clamp((m.x - p0.x) / w, 0.0f, 1.0f), my = std::clamp(1.0f - (m.y - p0.y) / h, 0.0f, 1.0f);
  const auto under = model.hit(mx, my, kPickRadius / w, kPickRadius / h);
  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    model.begin_gesture();
    if (under) {
      model.select(under);
      state.dragging = under;
    } else {
      state.dragging = model.add_point(mx, my);
    }
  }
  if (state.dragging) {
    if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      model.move_point(*state.dragging, mx, my);
    } else {
      state.dragging.reset();
      model.end_gesture();
    }
  } else if (model.in_gesture() && !ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
    model.end_gesture();
  }
  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Right) && under && !state.dragging) {
    model.remove_point(*under);
  }
  if (hovered && !state.dragging) {
    if (under) {
      const auto& p = pts[*under];
      ImGui::SetTooltip("point %zu: value %.4f, opacity %.3f, rgb %.2f %.2f %.2f\n(drag: move, right click: delete)",
                        *under, p.value, p.rgba.a, p.rgba.r, p.rgba.g, p.rgba.b);
    } else if (!histogram.empty()) {
      const std::size_t bins = histogram.counts.size();
      const std::size_t b = std::min(static_cast<std::size_t>(mx * static_cast<double>(bins)), bins - 1);
      ImGui::SetTooltip("value %.3f, opacity %.3f\nhistogram bin [%.3f, %.3f): %llu voxels (%.3g %%)\n(click: add a point)",
                        mx, my, static_cast<double>(b) / static_cast<double>(bins),
                        static_cast<double>(b + 1) / static_cast<double>(bins),
                        static_cast<unsigned long long>(histogram.counts[b]),
                        histogram.total > 0 ? 100.0 * static_cast<double>(histogram.counts[b]) /
                                                  static_cast<double>(histogram.total)
                                            : 0.0);
    }
  }

  // The colour strip: the TF's colours, with opacity over a dark ground.
  const ImVec2 s0 = ImGui::GetCursorScreenPos();
  ImGui::Dummy(ImVec2(w, strip));
  const int steps = std::clamp(static_cast<int>(w / 3.0f), 16, 256);
  const TransferFunction& tf = model.tf();
  for (int i = 0; i < steps; ++i) {
    const double a = static_cast<double>(i) / steps, b = static_cast<double>(i + 1) / steps;
    const ImU32 ca = colour_of(tf.evaluate(a)), cb = colour_of(tf.evaluate(b));
    const ImVec2 q0(s0.x + static_cast<float>(a) * w, s0.y), q1(s0.x + static_cast<float>(b) * w, s0.y + strip);
    dl->AddRectFilledMultiColor(q0, q1, ca, cb, cb, ca);
  }
}

}  // namespace

TfEditorRequest tf_editor_panel(TfEditorModel& model, const Histogram& histogram, TfEditorPanelState& state) {
  TfEditorRequest req;
  const TransferFunction& tf = model.tf();
  ImGui::Text("%s  (%zu points%s)", tf.name.c_str(), tf.points.size(), model.edited() ? ", edited" : "");
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("The name the nodes' records carry: the loaded TF's, or BASE*HASH once edited\n"
                      "(HASH: FNV-1a/64 of the points, first 8 hex digits)");
  }
  canvas(model, histogram, state);

  if (const auto sel = model.selected(); sel && *sel < model.points().size()) {
    const TfPoint p = model.points()[*sel];
    float rgb[3] = {static_cast<float>(p.rgba.r), static_cast<float>(p.rgba.g), static_cast<float>(p.rgba.b)};
    if (ImGui::ColorEdit3("colour", rgb)) model.set_colour(*sel, {rgb[0], rgb[1], rgb[2]});
    // A slider drag is one undo step: the gesture opens with its first change.
    float value = static_cast<float>(p.value), alpha = static_cast<float>(p.rgba.a);
    if (ImGui::SliderFloat("value", &value, 0.0f, 1.0f, "%.4f")) {
      model.begin_gesture();
      model.move_point(*sel, value, p.rgba.a);
    }
    if (ImGui::IsItemDeactivated()) model.end_gesture();
    if (ImGui::SliderFloat("opacity", &alpha, 0.0f, 1.0f, "%.4f")) {
      model.begin_gesture();
      model.move_point(*sel, p.value, alpha);
    }
    if (ImGui::IsItemDeactivated()) model.end_gesture();
    if (ImGui::Button("delete point")) model.remove_point(*sel);
    ImGui::SameLine();
  }
  ImGui::BeginDisabled(!model.can_undo());
  if (ImGui::Button("undo")) model.undo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!model.can_redo());
  if (ImGui::Button("redo")) model.redo();
  ImGui::EndDisabled();

  if (ImGui::BeginCombo("preset", model.base_name().c_str())) {
    for (const auto& name : transfer_function_presets()) {
      if (ImGui::Selectable(name.c_str(), name == model.base_name())) {
        if (auto loaded = load_transfer_function(name)) model.load(std::move(loaded).value());
      }
    }
    ImGui::EndCombo();
  }
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.65f);
  const bool enter = ImGui::InputTextWithHint("##tf_file", "FILE.json[#Name] (voltune or ParaView)", state.file,
                                              sizeof(state.file), ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if ((ImGui::Button("load") || enter) && state.file[0] != '\0') {
    if (auto loaded = load_transfer_function(state.file)) {
      model.load(std::move(loaded).value());
      state.status = std::string("loaded ") + state.file;
    } else {
      state.status = loaded.error().message;
    }
  }
  req.export_voltune = ImGui::Button("export voltune JSON");
  ImGui::SameLine();
  req.export_paraview = ImGui::Button("export ParaView JSON");
  if (!state.status.empty()) ImGui::TextWrapped("%s", state.status.c_str());
  return req;
}

}  // namespace voltune::gui
