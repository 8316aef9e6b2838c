// The plot's labels in the GUI's own font: Dear ImGui's default font (what
// the window draws with), measured without a window, laid out by
// head/pcp/label_layout.hpp for plot windows from small to wide; no two
// label boxes overlap and all lie inside the window's plot.
#include <catch2/catch.hpp>

#include <cfloat>
#include <memory>

#include <imgui.h>

#include "head/pcp/label_layout.hpp"

using namespace voltune;
using namespace voltune::pcp;

namespace {

struct ImGuiFont {
  ImGuiContext* context = ImGui::CreateContext();
  ImFont* font = nullptr;
  ImGuiFont() {
    ImGuiIO& io = ImGui::GetIO();
    font = io.Fonts->AddFontDefault();
    io.Fonts->Build();
  }
  ~ImGuiFont() { ImGui::DestroyContext(context); }
  TextMeasure measure() const {
    TextMeasure m;
    m.line_height = font->FontSize;  // ImGui::GetTextLineHeight()
    ImFont* f = font;
    m.width = [f](std::string_view s) { return f->CalcTextSizeA(f->FontSize, FLT_MAX, 0.0f, s.data(), s.data() + s.size()).x; };
    return m;
  }
};

PcpModel five_nodes(bool every_axis) {
  PcpModel m;
  const std::vector<std::string> ids{"left", "left-centre", "centre", "right-centre", "right"};
  m.set_nodes(ids);
  for (std::uint64_t f = 1; f <= 10; ++f) {
    for (std::size_t n = 0; n < ids.size(); ++n) {
      MetricRecord r;
      r.node = ids[n];
      r.frame_id = f;
      r.params.sample_dist = 0.25 * static_cast<double>(f);
      r.time_ms = 5.0 + 10.0 * static_cast<double>(n + f);
      r.samples = 100000 * (f + n);
      r.psnr = f == 3 ? std::optional<double>() : std::optional<double>(25.0 + static_cast<double>(f));
      m.add(r);
    }
  }
  if (every_axis)
    for (const auto& d : axis_defs()) m.set_visible(d.id, true);
  return m;
}

}  // namespace

TEST_CASE("plot labels in ImGui's default font never overlap nor leave the window", "[gui.labels]") {
  const ImGuiFont imgui;
  const TextMeasure font = imgui.measure();
  REQUIRE(font.line_height == Approx(13.0f));
  REQUIRE(font.width("imageFactor") > 0.0f);
  for (bool every_axis : {false, true}) {
    const PcpModel model = five_nodes(every_axis);
    for (const auto& [w, h] : {std::pair{300.0f, 160.0f}, std::pair{480.0f, 240.0f}, std::pair{864.0f, 415.0f},
                               std::pair{1600.0f, 500.0f}}) {
      INFO("window " << w << "x" << h << (every_axis ? ", every axis" : ""));
      const PlotLabels p = layout_plot_labels(model, w, h, font);
      REQUIRE_FALSE(p.labels.empty());
      std::size_t names = 0;
      for (std::size_t i = 0; i < p.labels.size(); ++i) {
        const LabelBox& a = p.labels[i];
        names += a.role == LabelBox::Role::AxisName ? 1 : 0;
        CHECK(a.x >= 0.0f);
        CHECK(a.y >= 0.0f);
        CHECK(a.x + a.w <= w);
        CHECK(a.y + a.h <= h);
        for (std::size_t j = i + 1; j < p.labels.size(); ++j) {
          const LabelBox& b = p.labels[j];
          INFO("'" << a.text << "' and '" << b.text << "'");
          CHECK_FALSE((a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h));
        }
      }
      // The twelve default axes are all named at every size here; every axis from 480 px wide.
      if (!every_axis || w >= 480.0f) CHECK(names == p.axes.size());
    }
  }
}
