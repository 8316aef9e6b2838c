#include "head/gui/pcp_view.hpp"

#include "head/gui/pcp_density_view.hpp"
#include "head/pcp/label_layout.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

namespace voltune::gui {

namespace {

using Clock = std::chrono::steady_clock;

constexpr ImU32 kAxisColour = IM_COL32(220, 220, 220, 255);
constexpr ImU32 kTickColour = IM_COL32(200, 200, 200, 200);
constexpr ImU32 kBandColour = IM_COL32(120, 120, 140, 70);
constexpr ImU32 kBrushColour = IM_COL32(255, 220, 90, 90);
constexpr ImU32 kBrushEdge = IM_COL32(255, 220, 90, 220);
constexpr ImU32 kBandText = IM_COL32(170, 170, 190, 255);
constexpr float kAxisGrab = 9.0f;  // px either side of an axis that count as "on" it

// FNV-1a over what the line layer shows.
struct Hasher {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  template <class T>
  void add(const T& v) { bytes(&v, sizeof(v)); }
};

float t_at(const pcp::AxisGeometry& a, float y) {
  const float len = a.y_bottom - a.y_top;
  return len != 0.0f ? (a.y_bottom - y) / len : 0.0f;
}

}  // namespace

ImU32 to_imgui(const pcp::Rgba& c, float alpha_scale) {
  const auto byte = [](float v) { return static_cast<int>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
  return IM_COL32(byte(c.r), byte(c.g), byte(c.b), byte(c.a * alpha_scale));
}

int PcpView::axis_at(float x) const {
  int best = -1;
  float best_d = kAxisGrab;
  for (std::size_t i = 0; i < axes_.size(); ++i) {
    const float d = std::fabs(axes_[i].x + canvas_.x - x);
    if (d <= best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

void PcpView::legend(const pcp::PcpModel& model) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const float h = ImGui::GetTextLineHeight();
  if (model.colour_mode() == pcp::ColourMode::ByNode) {
    if (model.aggregation() == pcp::Aggregation::Global) {
      const ImVec2 p = ImGui::GetCursorScreenPos();
      dl->AddRectFilled(p, ImVec2(p.x + h, p.y + h), to_imgui(pcp::kWallColour));
      ImGui::Dummy(ImVec2(h, h));
      ImGui::SameLine();
      ImGui::TextUnformatted("whole wall");
      return;
    }
    const auto& ids = model.node_ids();
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (i > 0) ImGui::SameLine();
      const ImVec2 p = ImGui::GetCursorScreenPos();
      dl->AddRectFilled(p, ImVec2(p.x + h, p.y + h), to_imgui(pcp::node_colour(i)));
      ImGui::Dummy(ImVec2(h, h));
      ImGui::SameLine();
      ImGui::TextUnformatted(ids[i].c_str());
    }
  } else {
    ImGui::TextUnformatted("old");
    ImGui::SameLine();
    const ImVec2 p = ImGui::GetCursorScreenPos();
    const int steps = 24;
    const float w = 8.0f;
    for (int i = 0; i < steps; ++i) {
      const float x = p.x + static_cast<float>(i) * w;
      dl->AddRectFilled(ImVec2(x, p.y), ImVec2(x + w, p.y + h),
                        to_imgui(pcp::chronological_colour(static_cast<double>(i) / (steps - 1))));
    }
    ImGui::Dummy(ImVec2(w * steps, h));
    ImGui::SameLine();
    ImGui::TextUnformatted("new");
  }
}

void PcpView::draw_extras(ImDrawList* target, ImVec2 origin, const pcp::PcpModel& model, const PlotExtras& extras) {
  if (!extras.bands || extras.summary == nullptr) return;
  const pcp::PlotSummary& sum = *extras.summary;
  draw_band(target, origin, axes_, model, sum.wall(), IM_COL32(230, 230, 230, 40), IM_COL32(255, 255, 255, 150), 1.5f);
  const ImU32 fill = to_imgui(kOutlierColour, 0.22f), line = to_imgui(kOutlierColour, 0.55f);
  for (std::size_t i = 0; i < sum.outlier_bands().size(); ++i) {
    const auto& band = sum.outlier_bands()[i];
    draw_node_lines(target, origin, axes_, model, band.node, line, 1.0f);
    draw_band(target, origin, axes_, model, band, fill, to_imgui(kOutlierColour), 2.5f);
  }
}

double PcpView::draw(pcp::PcpModel& model, const PcpViewStyle& style, bool layered, const PlotExtras& extras) {
  const auto t0 = Clock::now();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImVec2 size = ImGui::GetContentRegionAvail();
  size.x = std::max(size.x, 120.0f);
  size.y = std::max(size.y, 90.0f);
  canvas_ = {origin.x, origin.y, size.x, size.y};
  ImGui::InvisibleButton("##pcp_canvas", size, ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
  const bool hovered = ImGui::IsItemHovered();
  const float text_h = ImGui::GetTextLineHeight();

  // Axes and every label laid out for this canvas (head/pcp/label_layout.hpp):
  // the same layout the wall's overlay draws, measured in the window's font.
  pcp::TextMeasure font;
  font.line_height = text_h;
  font.width = [](std::string_view s) { return ImGui::CalcTextSize(s.data(), s.data() + s.size()).x; };
  pcp::PlotLabels plot_labels = pcp::layout_plot_labels(model, size.x, size.y, font);
  const pcp::Margins margins = plot_labels.margins;
  labels_shown_ = plot_labels.labels.size();
  labels_dropped_ = plot_labels.dropped;
  density_shown_ = extras.wants_density(model.lines().size());
  rows_shown_ = model.lines().size();
  // Lines are laid out again only when what they show changed (at 2000
  // lines that is most of a redraw's cost); density mode lays out none.
  const LayoutKey lkey{model.revision(), model.brush_revision(), static_cast<int>(model.colour_mode()), size.x, size.y,
                       margins.left, margins.right, margins.top, margins.bottom};
  if (density_shown_) {
    density_.update(model);
    if (!lines_.empty()) lines_.clear();
    layout_key_ = {};
  } else if (!(lkey == layout_key_)) {
    model.layout_into(lines_, size.x, size.y, margins);
    layout_key_ = lkey;
  }
  axes_ = std::move(plot_labels.axes);

  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->PushClipRect(origin, ImVec2(origin.x + size.x, origin.y + size.y), true);
  const auto at = [&](float x, float y) { return ImVec2(origin.x + x, origin.y + y); };

  // Bands behind everything, then the lines: the unselected ones dim and
  // underneath, the selected on top.
  const bool any_brush = model.has_active_brushes();
  const auto draw_lines = [&](ImDrawList* target) {
    for (const auto& a : axes_) {
      const float hb = a.band_height * 0.5f;
      for (float yc : {a.y_above, a.y_pos_infinite, a.y_below, a.y_neg_infinite, a.y_missing}) {
        target->AddRectFilled(at(a.x - 5.0f, yc - hb), at(a.x + 5.0f, yc + hb), kBandColour);
      }
    }
    if (density_shown_) {
      draw_density(target, origin, axes_, density_, any_brush);
      draw_extras(target, origin, model, extras);
      return;
    }
    for (int pass = 0; pass < 2; ++pass) {
      const bool want_selected = pass == 1;
      for (const auto& line : lines_) {
        if (line.selected != want_selected || line.points.size() < 2) continue;
        points_.resize(line.points.size());
        for (std::size_t i = 0; i < line.points.size(); ++i) points_[i] = at(line.points[i].x, line.points[i].y);
        const bool dim = any_brush && !line.selected;
        target->AddPolyline(points_.data(), static_cast<int>(points_.size()),
                            to_imgui(line.colour, dim ? style.unselected_alpha : 0.95f), ImDrawFlags_None,
                            dim ? style.unselected_thickness : style.selected_thickness);
      }
    }
    draw_extras(target, origin, model, extras);
  };
  if (!layered) {
    draw_lines(dl);
  } else {
    Hasher key;
    key.add(origin.x);
    key.add(origin.y);
    key.add(size.x);
    key.add(size.y);
    key.add(any_brush);
    key.add(style);
    for (const auto& a : axes_) {
      key.add(a.x);
      key.add(a.y_above);
      key.add(a.y_missing);
      key.add(a.band_height);
    }
    // What the lines (or the density) show, by the counters of what they
    // derive from, not by every point: O(1) a frame at any number of rows.
    key.add(density_shown_);
    if (density_shown_) {
      key.add(density_.counts_revision());
    } else {
      key.add(layout_key_);
    }
    key.add(extras.bands);
    key.add(extras.summary != nullptr ? extras.summary->revision() : 0);
    if (!layer_) layer_ = std::make_unique<ImDrawList>(ImGui::GetDrawListSharedData());
    if (key.h != layer_key_ || layer_->CmdBuffer.Size == 0) {
      layer_->_ResetForNewFrame();
      layer_->Flags = dl->Flags;  // the window's anti-aliasing settings
      layer_->PushTextureID(ImGui::GetIO().Fonts->TexID);
      layer_->PushClipRect(origin, ImVec2(origin.x + size.x, origin.y + size.y), false);
      draw_lines(layer_.get());
      layer_->PopClipRect();
      layer_->PopTextureID();
      layer_key_ = key.h;
      ++layer_rebuilds_;
    }
  }
  // Axes, ticks, brushes, labels.
  char buf[64];
  for (std::size_t i = 0; i < axes_.size(); ++i) {
    const auto& a = axes_[i];
    dl->AddLine(at(a.x, a.y_top), at(a.x, a.y_bottom), kAxisColour, 1.5f);
    for (const auto& t : a.ticks) dl->AddLine(at(a.x - 4.0f, t.y), at(a.x, t.y), kTickColour);
    const auto& brushes = model.brushes(a.id);
    for (std::size_t b = 0; b < a.brush_y.size(); ++b) {
      const auto [y0, y1] = a.brush_y[b];
      dl->AddRectFilled(at(a.x - 6.0f, y0), at(a.x + 6.0f, y1), kBrushColour);
      dl->AddRect(at(a.x - 6.0f, y0), at(a.x + 6.0f, y1), kBrushEdge);
    }
    const float hb = a.band_height * 0.5f;
    for (const auto& b : brushes) {
      if (b.include_missing) dl->AddRect(at(a.x - 7.0f, a.y_missing - hb), at(a.x + 7.0f, a.y_missing + hb), kBrushEdge);
      if (b.include_infinite) {
        dl->AddRect(at(a.x - 7.0f, a.y_pos_infinite - hb), at(a.x + 7.0f, a.y_pos_infinite + hb), kBrushEdge);
        dl->AddRect(at(a.x - 7.0f, a.y_neg_infinite - hb), at(a.x + 7.0f, a.y_neg_infinite + hb), kBrushEdge);
      }
    }
  }
  // Names, tick labels and band names where the layout put them; the name of
  // an axis being dragged follows the mouse.
  for (const auto& b : plot_labels.labels) {
    const std::string& text = b.text;
    if (b.role != pcp::LabelBox::Role::AxisName) {
      dl->AddText(at(b.x, b.y), b.role == pcp::LabelBox::Role::Tick ? kTickColour : kBandText, text.c_str());
      continue;
    }
    const bool moving = drag_ == Drag::Move && drag_axis_ == static_cast<int>(b.axis);
    const float lx = moving ? ImGui::GetIO().MousePos.x - origin.x - b.w * 0.5f : b.x;
    dl->AddText(at(lx, b.y), moving ? kBrushEdge : kAxisColour, text.c_str());
  }
  // The outlier nodes named at the right end of their median line.
  if (extras.bands && extras.summary != nullptr && !axes_.empty()) {
    const auto& a = axes_.back();
    const auto& sum = *extras.summary;
    std::vector<std::pair<float, std::size_t>> labels;  // y, outlier; pushed apart so none overlap
    for (std::size_t i = 0; i < sum.outlier_bands().size(); ++i) {
      const double v = sum.outlier_bands()[i].axes[pcp::index_of(a.id)].median;
      labels.emplace_back(axis_y(a, model.position(a.id, std::isnan(v) ? std::nullopt : std::optional<double>(v)).t) - text_h, i);
    }
    std::sort(labels.begin(), labels.end());
    for (std::size_t i = 1; i < labels.size(); ++i) labels[i].first = std::max(labels[i].first, labels[i - 1].first + text_h);
    for (const auto& [y, i] : labels) {
      const auto& o = sum.outliers().outliers[i];
      const std::string& id = o.node < model.node_ids().size() ? model.node_ids()[o.node] : std::string("?");
      std::snprintf(buf, sizeof(buf), "%s %.1fx", id.c_str(), o.ratio);
      const float w = ImGui::CalcTextSize(buf).x;
      dl->AddRectFilled(at(size.x - w - 4.0f, y), at(size.x, y + text_h), IM_COL32(0, 0, 0, 160));
      dl->AddText(at(size.x - w - 2.0f, y), to_imgui(kOutlierColour), buf);
    }
  }
  // After a TF edit the quality of the newest lines is absent because the
  // new TF's reference is still being rendered: said once, on the first
  // quality axis's NaN band, so it does not read as quality lost for good.
  if (const std::size_t pending = model.history().reference_pending_nodes(); pending > 0) {
    for (const auto& a : axes_) {
      if (a.id != pcp::AxisId::Psnr && a.id != pcp::AxisId::Mssim && a.id != pcp::AxisId::Ssim) continue;
      std::snprintf(buf, sizeof(buf), "reference pending (%zu)", pending);
      const ImVec2 ts = ImGui::CalcTextSize(buf);
      const float lx = std::min(a.x + 4.0f, size.x - ts.x - 2.0f);
      const float ly = a.y_missing - text_h * 0.5f;
      dl->AddRectFilled(at(lx - 2.0f, ly), at(lx + ts.x + 2.0f, ly + text_h), IM_COL32(0, 0, 0, 170));
      dl->AddText(at(lx, ly), IM_COL32(240, 200, 90, 255), buf);
      break;
    }
  }

  // Interaction.
  const ImGuiIO& io = ImGui::GetIO();
  const float label_zone = origin.y + margins.top;
  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    const int hit = axis_at(io.MousePos.x);
    if (hit >= 0) {
      drag_axis_ = hit;
      drag_y0_ = io.MousePos.y;
      drag_x0_ = io.MousePos.x;
      drag_ = io.MousePos.y < label_zone ? Drag::Move : Drag::Brush;
    }
  }
  if (drag_ == Drag::Brush && drag_axis_ >= 0 && drag_axis_ < static_cast<int>(axes_.size())) {
    const auto& a = axes_[static_cast<std::size_t>(drag_axis_)];
    const float y1 = io.MousePos.y;
    dl->AddRectFilled(ImVec2(origin.x + a.x - 7.0f, std::min(drag_y0_, y1)),
                      ImVec2(origin.x + a.x + 7.0f, std::max(drag_y0_, y1)), kBrushColour);
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      if (std::fabs(y1 - drag_y0_) < 3.0f) {
        model.clear_brushes(a.id);
      } else {
        model.add_brush_normalised(a.id, t_at(a, drag_y0_ - origin.y), t_at(a, y1 - origin.y));
      }
      drag_ = Drag::None;
    }
  } else if (drag_ == Drag::Move && drag_axis_ >= 0 && drag_axis_ < static_cast<int>(axes_.size())) {
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      // Drop: the axis goes to the slot nearest the mouse.
      std::size_t to = 0;
      float best = 1e30f;
      for (std::size_t i = 0; i < axes_.size(); ++i) {
        const float d = std::fabs(origin.x + axes_[i].x - io.MousePos.x);
        if (d < best) {
          best = d;
          to = i;
        }
      }
      model.move_visible_axis(static_cast<std::size_t>(drag_axis_), to);
      drag_ = Drag::None;
    }
  } else {
    drag_ = Drag::None;
  }
  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Right)) {
    const int hit = axis_at(io.MousePos.x);
    if (hit >= 0) {
      menu_axis_ = axes_[static_cast<std::size_t>(hit)].id;
      const pcp::AxisRange r = model.range(*menu_axis_);
      fixed_min_ = r.min;
      fixed_max_ = r.max;
      menu_error_.clear();
      ImGui::OpenPopup("pcp_axis_menu");
    }
  }
  if (hovered && drag_ == Drag::None) {
    const int hit = axis_at(io.MousePos.x);
    if (hit >= 0) {
      const auto& a = axes_[static_cast<std::size_t>(hit)];
      ImGui::BeginTooltip();
      ImGui::Text("%.*s%s%.*s", static_cast<int>(a.label.size()), a.label.data(), a.unit.empty() ? "" : " in ",
                  static_cast<int>(a.unit.size()), a.unit.data());
      ImGui::Text("range %.4g .. %.4g, %s%s", a.range.min, a.range.max,
                  a.settings.scale == pcp::Scale::Log ? "log" : "linear", a.settings.inverted ? ", inverted" : "");
      ImGui::TextUnformatted("drag: brush  click: clear  drag label: move  right-click: menu");
      ImGui::EndTooltip();
    }
  }
  dl->PopClipRect();
  axis_menu(model);
  last_ms_ = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return last_ms_;
}

void PcpView::axis_menu(pcp::PcpModel& model) {
  if (!ImGui::BeginPopup("pcp_axis_menu")) return;
  if (!menu_axis_) {
    ImGui::EndPopup();
    return;
  }
  const pcp::AxisId id = *menu_axis_;
  const pcp::AxisDef& def = pcp::axis_def(id);
  ImGui::Text("%.*s", static_cast<int>(def.label.size()), def.label.data());
  ImGui::Separator();
  const pcp::AxisSettings s = model.settings(id);
  if (ImGui::RadioButton("linear", s.scale == pcp::Scale::Linear)) (void)model.set_scale(id, pcp::Scale::Linear);
  ImGui::SameLine();
  if (ImGui::RadioButton("log", s.scale == pcp::Scale::Log)) {
    if (auto st = model.set_scale(id, pcp::Scale::Log); !st) menu_error_ = st.error().message;
  }
  bool inverted = s.inverted;
  if (ImGui::Checkbox("inverted", &inverted)) model.set_inverted(id, inverted);
  bool automatic = s.auto_range;
  if (ImGui::Checkbox("auto range", &automatic) && automatic) model.set_auto_range(id);
  ImGui::SetNextItemWidth(110.0f);
  ImGui::InputDouble("min", &fixed_min_, 0.0, 0.0, "%.6g");
  ImGui::SetNextItemWidth(110.0f);
  ImGui::InputDouble("max", &fixed_max_, 0.0, 0.0, "%.6g");
  if (ImGui::Button("set fixed range")) {
    if (auto st = model.set_fixed_range(id, fixed_min_, fixed_max_); !st) {
      menu_error_ = st.error().message;
    } else {
      menu_error_.clear();
    }
  }
  ImGui::Separator();
  const auto& brushes = model.brushes(id);
  for (std::size_t b = 0; b < brushes.size(); ++b) {
    ImGui::PushID(static_cast<int>(b));
    ImGui::Text("brush %.4g .. %.4g%s%s", brushes[b].lo, brushes[b].hi, brushes[b].include_infinite ? " +inf" : "",
                brushes[b].include_missing ? " NaN" : "");
    ImGui::SameLine();
    const bool remove = ImGui::SmallButton("remove");
    ImGui::PopID();
    if (remove) {
      model.remove_brush(id, b);
      break;
    }
  }
  if (!brushes.empty() && ImGui::MenuItem("clear brushes")) model.clear_brushes(id);
  if (ImGui::MenuItem("hide axis")) model.set_visible(id, false);
  if (!menu_error_.empty()) ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.4f, 1.0f), "%s", menu_error_.c_str());
  ImGui::EndPopup();
}

}  // namespace voltune::gui
