// The plot's labels laid out for the size it is drawn at (label_layout.hpp):
// on the 1/10-scale local wall (1080x410, tiles of 240x410), on the paper's
// wall (10800x4096, tiles of 2400x4096) and in small GUI windows, no two
// label boxes overlap and every box lies inside what can be drawn. The wall's
// boxes are those make_plot_overlay sends (measured in the nodes' font), the
// GUI's in ImGui's default font (ProggyClean: 7 px a glyph, 13 px a line).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common/overlay_raster.hpp"
#include "head/pcp/label_layout.hpp"
#include "head/pcp/overlay_geometry.hpp"
#include "pcp_test_util.hpp"

using namespace voltune;
using namespace voltune::pcp;
using voltune::pcp::test::kInf;
using voltune::pcp::test::kNaN;
using voltune::pcp::test::record;

namespace {

const std::vector<std::string> kLocalNodes{"left", "left-centre", "centre", "right-centre", "right"};

// Five nodes, twenty frames each, values spread over several decades, some
// outside the bands' reach (NaN quality, +inf PSNR).
PcpModel wall_model() {
  PcpModel m;
  m.set_nodes(kLocalNodes);
  for (std::uint64_t f = 1; f <= 20; ++f) {
    for (std::size_t n = 0; n < kLocalNodes.size(); ++n) {
      MetricRecord r = record(kLocalNodes[n], f);
      r.params.sample_dist = 0.25 * static_cast<double>(1 + f % 8);
      r.params.image_factor = 1.0 + static_cast<double>(f % 4);
      r.time_ms = 3.0 + 97.0 * static_cast<double>((f * 7 + n * 3) % 20) / 19.0;
      r.samples = 100000 + 250000 * ((f + n) % 9);
      r.td = 1000 * (f + n);
      r.ert_percent = 100.0 * static_cast<double>((f + n) % 5) / 4.0;
      r.psnr = f % 6 == 0 ? kNaN : f % 7 == 0 ? kInf : 20.0 + static_cast<double>(f + n);
      r.mssim = f % 6 == 0 ? kNaN : 0.8 + 0.01 * static_cast<double>(f % 10);
      m.add(r);
    }
  }
  return m;
}

PcpModel all_axes_model() {
  PcpModel m = wall_model();
  for (const auto& d : axis_defs()) m.set_visible(d.id, true);
  (void)m.set_scale(AxisId::Samples, Scale::Log);
  m.set_inverted(AxisId::TimeMs, true);
  return m;
}

TextMeasure imgui_default_font() {
  TextMeasure t;
  t.line_height = 13.0f;
  t.width = [](std::string_view s) { return 7.0f * static_cast<float>(s.size()); };
  return t;
}

bool overlap(const LabelBox& a, const LabelBox& b) {
  return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

// No two boxes overlap, every box inside `area`; every axis named unless
// there is not room for it (every axis of the model in a small window).
void check_labels(const PlotLabels& p, const LabelArea& area, bool every_axis_named = true) {
  REQUIRE_FALSE(p.labels.empty());
  for (std::size_t i = 0; i < p.labels.size(); ++i) {
    const LabelBox& a = p.labels[i];
    INFO("box " << i << " '" << a.text << "' at " << a.x << "," << a.y << " size " << a.w << "x" << a.h);
    CHECK(a.w > 0.0f);
    CHECK(a.x >= area.x0);
    CHECK(a.y >= area.y0);
    CHECK(a.x + a.w <= area.x1);
    CHECK(a.y + a.h <= area.y1);
    for (std::size_t j = i + 1; j < p.labels.size(); ++j) {
      INFO("against box " << j << " '" << p.labels[j].text << "' at " << p.labels[j].x << "," << p.labels[j].y);
      CHECK_FALSE(overlap(a, p.labels[j]));
    }
  }
  std::vector<bool> named(p.axes.size(), false);
  for (const auto& b : p.labels)
    if (b.role == LabelBox::Role::AxisName) named[b.axis] = true;
  if (every_axis_named) CHECK(std::count(named.begin(), named.end(), true) == static_cast<long>(p.axes.size()));
}

std::size_t count_role(const PlotLabels& p, LabelBox::Role role) {
  return static_cast<std::size_t>(
      std::count_if(p.labels.begin(), p.labels.end(), [&](const LabelBox& b) { return b.role == role; }));
}

// The wall: the placement's boxes in wall pixels lie on the wall.
void check_on_wall(const PlotLabels& p, const OverlayPlacement& place) {
  check_labels(p, overlay_label_area(place));
  const auto x0 = static_cast<float>(place.x), y0 = static_cast<float>(place.y);
  for (const auto& b : p.labels) {
    INFO("'" << b.text << "' at wall x " << x0 + b.x);
    CHECK(x0 + b.x >= 0.0f);
    CHECK(x0 + b.x + b.w <= static_cast<float>(place.wall_width));
    CHECK(y0 + b.y >= 0.0f);
    CHECK(y0 + b.y + b.h <= static_cast<float>(place.wall_height));
  }
}

}  // namespace

TEST_CASE("abbreviations cut words, then single words with a dot", "[head.pcp.labels]") {
  const auto a = abbreviations("sampleDist");
  REQUIRE(a.size() >= 3);
  CHECK(a.front() == "sampleDist");
  CHECK(std::find(a.begin(), a.end(), "samDis") != a.end());
  CHECK(a.back() == "sD");
  const auto b = abbreviations("right-centre");
  CHECK(std::find(b.begin(), b.end(), "rig-cen") != b.end());
  CHECK(b.back() == "r-c");
  const auto c = abbreviations("samples");
  CHECK(c[1] == "sample.");
  CHECK(c.back() == "sa.");
  CHECK(abbreviations("td") == std::vector<std::string>{"td"});
}

TEST_CASE("labels on the local wall: 1080x410, tiles of 240x410", "[head.pcp.labels]") {
  const PcpModel model = wall_model();
  const OverlayPlacement place = default_placement(1080, 410);
  CHECK(place.width == 320);
  CHECK(place.height == 180);
  const PlotLabels p = overlay_labels(model, place);
  check_on_wall(p, place);
  CHECK(p.name_rows >= 2);
  // The node axis names every node, if only abbreviated; the bands' NaN is named.
  CHECK(count_role(p, LabelBox::Role::Tick) >= 5);
  CHECK(count_role(p, LabelBox::Role::Band) >= 1);
  // What the overlay sends is what was laid out.
  const PlotOverlay o = make_plot_overlay(model, place);
  CHECK(o.texts.size() == p.labels.size());
  CHECK(validate_overlay(o, "overlay"));

  SECTION("a plot reaching past the wall's left and bottom edges") {
    OverlayPlacement off = place;
    off.x = -60;
    off.y = 300;
    check_on_wall(overlay_labels(model, off), off);
  }
  SECTION("a plot at the wall's right edge, over three tiles") {
    OverlayPlacement right = place;
    right.x = 1080 - 500;
    right.width = 520;
    right.height = 300;
    check_on_wall(overlay_labels(model, right), right);
  }
  SECTION("every axis shown") {
    check_on_wall(overlay_labels(all_axes_model(), place), place);
  }
  SECTION("the whole wall") {
    OverlayPlacement whole = place;
    whole.x = 0;
    whole.y = 0;
    whole.width = 1080;
    whole.height = 410;
    const PlotLabels w = overlay_labels(model, whole);
    check_on_wall(w, whole);
    CHECK(count_role(w, LabelBox::Role::Tick) >= 20);
  }
}

TEST_CASE("labels on the paper's wall: 10800x4096, tiles of 2400x4096", "[head.pcp.labels]") {
  const PcpModel model = wall_model();
  const OverlayPlacement place = default_placement(10800, 4096);
  CHECK(place.width == 1760);
  CHECK(place.height == 1000);
  const PlotLabels p = overlay_labels(model, place);
  check_on_wall(p, place);
  // Room enough for every name in full and every band's name.
  for (const auto& b : p.labels) {
    if (b.role == LabelBox::Role::AxisName) CHECK(b.text == axis_name_text(p.axes[b.axis]));
  }
  CHECK(count_role(p, LabelBox::Role::Band) == 5);
  for (const auto& b : p.labels) {
    if (b.role == LabelBox::Role::Tick && b.axis == 0) CHECK(std::find(kLocalNodes.begin(), kLocalNodes.end(), b.text) != kLocalNodes.end());
  }
  SECTION("every axis shown") { check_on_wall(overlay_labels(all_axes_model(), place), place); }
  SECTION("across the seam of two tiles") {
    OverlayPlacement seam = place;
    seam.x = 2400 - 880;
    check_on_wall(overlay_labels(model, seam), seam);
  }
}

TEST_CASE("labels in small GUI windows", "[head.pcp.labels]") {
  const PcpModel model = wall_model();
  const PcpModel every = all_axes_model();
  for (const auto& [w, h] : {std::pair{640.0f, 300.0f}, std::pair{420.0f, 200.0f}, std::pair{1280.0f, 400.0f},
                             std::pair{300.0f, 160.0f}}) {
    INFO("window " << w << "x" << h);
    for (const PcpModel* m : {&model, &every}) {
      const PlotLabels p = layout_plot_labels(*m, w, h, imgui_default_font());
      // Every one of the model's axes in a window this small: some stay unnamed (hover names them).
      const bool room_for_all = m == &model || w >= 640.0f;
      check_labels(p, LabelArea{0.0f, 0.0f, w, h}, room_for_all);
      // The lines are laid out with the same margins: the axes sit inside the plot.
      for (const auto& a : p.axes) {
        CHECK(a.x > 0.0f);
        CHECK(a.x < w);
        CHECK(a.y_top > p.margins.top - 1e-3f);
      }
    }
  }
}

TEST_CASE("the nodes' font measures what it draws", "[head.pcp.labels]") {
  CHECK(overlay_text_width("", 2) == 0);
  CHECK(overlay_text_width("abc", 2) == 2 * overlay_text_width("abc", 1));
  CHECK(overlay_text_width("imageFactor", 1) > overlay_text_width("imaFac", 1));
  CHECK(overlay_line_height(3) == 36);
  // A text drawn at x touches no pixel at or right of x + its width, nor below a line.
  std::vector<std::uint8_t> px(4 * 200 * 40, 0);
  PlotOverlay o;
  o.visible = true;
  o.width = 200;
  o.height = 40;
  o.opacity = 1.0;
  o.background = {0, 0, 0, 0};
  o.texts.push_back({"imageFactor gjpqy", {0, 0}, {255, 255, 255, 255}, 2});
  composite_overlay(o, 0, 0, px.data(), 200, 40);
  const auto w = overlay_text_width(o.texts[0].text, 2), h = overlay_line_height(2);
  std::size_t inked = 0, outside = 0;
  for (std::uint32_t y = 0; y < 40; ++y) {
    for (std::uint32_t x = 0; x < 200; ++x) {
      if (px[4 * (y * 200 + x)] == 0) continue;
      ++inked;
      if (x >= w || y >= h) ++outside;
    }
  }
  CHECK(inked > 100);
  CHECK(outside == 0);
}

TEST_CASE("what the label layout keeps at each size (printed, not asserted)", "[head.pcp.labels]") {
  const PcpModel model = wall_model();
  const auto report = [](const char* what, const PlotLabels& p) {
    std::size_t names = 0, abbreviated = 0;
    for (const auto& b : p.labels) {
      if (b.role != LabelBox::Role::AxisName) continue;
      ++names;
      if (b.text != axis_name_text(p.axes[b.axis])) ++abbreviated;
    }
    WARN(what << ": " << p.axes.size() << " axes, " << names << " named (" << abbreviated << " abbreviated) in "
              << p.name_rows << " row(s); " << count_role(p, LabelBox::Role::Tick) << " tick labels, "
              << count_role(p, LabelBox::Role::Band) << " band names; " << p.dropped << " left out");
  };
  report("local wall 320x180", overlay_labels(model, default_placement(1080, 410)));
  report("paper wall 1760x1000", overlay_labels(model, default_placement(10800, 4096)));
  report("GUI 640x300", layout_plot_labels(model, 640.0f, 300.0f, imgui_default_font()));
  report("GUI 1280x400", layout_plot_labels(model, 1280.0f, 400.0f, imgui_default_font()));
}

TEST_CASE("the local wall's tiles together draw every label whole", "[head.pcp.labels]") {
  // configs/local-5x1.json: five 240x410 tiles, 30 px blend zones. Each node
  // draws the part of the overlay on its tile; wherever a tile covers a wall
  // pixel it shows what one picture of the whole wall shows there, so no
  // label is cut at a tile's edge.
  const PcpModel model = wall_model();
  OverlayPlacement place = default_placement(1080, 410);
  place.x = 150;  // across the seams of three tiles
  const PlotOverlay o = make_plot_overlay(model, place);
  constexpr std::uint32_t kW = 1080, kH = 410, kTile = 240, kStep = 210;
  std::vector<std::uint8_t> wall(std::size_t{kW} * kH * 4, 0);
  composite_overlay(o, 0, 0, wall.data(), kW, kH);
  std::size_t differing = 0, compared = 0;
  for (std::uint32_t tx = 0; tx + kTile <= kW; tx += kStep) {
    std::vector<std::uint8_t> tile(std::size_t{kTile} * kH * 4, 0);
    composite_overlay(o, tx, 0, tile.data(), kTile, kH);
    for (std::uint32_t y = 0; y < kH; ++y) {
      for (std::uint32_t x = 0; x < kTile; ++x) {
        for (int c = 0; c < 3; ++c) {
          const int a = tile[4 * (std::size_t{y} * kTile + x) + c], b = wall[4 * (std::size_t{y} * kW + tx + x) + c];
          ++compared;
          if (std::abs(a - b) > 1) ++differing;
        }
      }
    }
  }
  CHECK(compared == std::size_t{5} * kTile * kH * 3);
  CHECK(differing == 0);
}
