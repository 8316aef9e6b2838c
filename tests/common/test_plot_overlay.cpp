// The plot overlay's wire form and its rasteriser (common/plot_overlay.hpp,
// common/overlay_raster.hpp): lines survive the bytes exactly, bad bytes are
// refused with what was wrong, and pixels land where the geometry says.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "common/overlay_raster.hpp"
#include "common/protocol.hpp"

using namespace voltune;

namespace {

struct Canvas {
  std::uint32_t w, h;
  std::vector<std::uint8_t> px;
  Canvas(std::uint32_t width, std::uint32_t height) : w(width), h(height), px(std::size_t{width} * height * 4, 0) {}
  const std::uint8_t* at(std::uint32_t x, std::uint32_t y) const { return px.data() + 4 * (std::size_t{y} * w + x); }
};

PlotOverlay bare(std::int32_t x, std::int32_t y, std::uint32_t w, std::uint32_t h) {
  PlotOverlay o;
  o.visible = true;
  o.x = x;
  o.y = y;
  o.width = w;
  o.height = h;
  o.opacity = 1.0;
  o.background = {0, 0, 0, 0};
  return o;
}

}  // namespace

TEST_CASE("Overlay lines round-trip through their bytes and bad bytes are refused", "[overlay]") {
  std::vector<OverlayLine> lines{{{1, 2, 3, 4}, 1.5f, {{0, 0}, {65535, 1}, {7, 9}}}, {{9, 8, 7, 6}, 0.25f, {{3, 4}, {5, 6}}}};
  const auto bytes = encode_overlay_lines(lines);
  CHECK(bytes.size() == 2 * 7 + 4 * 5);
  auto back = decode_overlay_lines(bytes, "lines");
  REQUIRE(back.ok());
  REQUIRE(back->size() == 2);
  CHECK((*back)[0].points == lines[0].points);
  CHECK((*back)[0].rgba == lines[0].rgba);
  CHECK((*back)[0].width_px == 1.5f);
  CHECK((*back)[1].width_px == 0.25f);
  // Truncated anywhere: an error naming the line, never a read past the end.
  for (std::size_t n = 1; n < bytes.size(); ++n) {
    if (n == 7 + 12) continue;  // exactly the first line: valid
    const auto r = decode_overlay_lines(std::span(bytes.data(), n), "lines");
    INFO(n);
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains("lines: line"));
  }
  std::vector<std::uint8_t> one_point{1, 2, 3, 4, 16, 1, 0, 0, 0, 0, 0};
  CHECK_THAT(decode_overlay_lines(one_point, "x").error().message, Catch::Contains("at least 2"));
}

TEST_CASE("Overlay messages round-trip and out-of-range fields are refused", "[overlay]") {
  protocol::Overlay m{"session-1", 3, bare(-5, 10, 200, 100)};
  m.overlay.lines.push_back({{255, 0, 0, 255}, 2.0f, {{0, 0}, {65535, 65535}}});
  m.overlay.texts.push_back({"sampleDist", {100, 200}, {1, 2, 3, 4}, 2});
  const std::string bytes = protocol::encode({1, m});
  auto parsed = protocol::parse_message(bytes, "test", protocol::Channel::Events);
  REQUIRE(parsed.ok());
  const auto& back = std::get<protocol::Overlay>(parsed->body);
  CHECK(back.revision == 3);
  CHECK(back.overlay.x == -5);
  CHECK(back.overlay.width == 200);
  CHECK(back.overlay.lines.size() == 1);
  CHECK(back.overlay.texts.at(0).text == "sampleDist");
  CHECK(back.overlay.texts.at(0).scale == 2);
  // Records socket: not a display's message.
  CHECK_FALSE(protocol::parse_message(bytes, "test", protocol::Channel::Records).ok());
  auto j = nlohmann::json::parse(bytes);
  j["body"]["opacity"] = 1.5;
  auto bad = protocol::parse_message(j.dump(), "test", protocol::Channel::Events);
  REQUIRE_FALSE(bad.ok());
  CHECK_THAT(bad.error().message, Catch::Contains("opacity"));
  j = nlohmann::json::parse(bytes);
  j["body"]["texts"][0]["text"] = "tab\there";
  bad = protocol::parse_message(j.dump(), "test", protocol::Channel::Events);
  REQUIRE_FALSE(bad.ok());
  CHECK_THAT(bad.error().message, Catch::Contains("printable ASCII"));
  j = nlohmann::json::parse(bytes);
  j["body"]["lines"] = "AAAA";  // 3 bytes: a truncated header
  CHECK_FALSE(protocol::parse_message(j.dump(), "test", protocol::Channel::Events).ok());
}

TEST_CASE("The rasteriser draws lines where they are and only inside the rectangle", "[overlay]") {
  // A horizontal line through the middle of a 100 x 50 rectangle at wall
  // (40, 30), drawn on a canvas whose first pixel is wall (20, 20).
  PlotOverlay o = bare(40, 30, 100, 50);
  o.lines.push_back({{255, 0, 0, 255}, 2.0f, {{0, 32768}, {65535, 32768}}});
  Canvas c(200, 100);
  const OverlayDrawStats s = composite_overlay(o, 20, 20, c.px.data(), c.w, c.h);
  CHECK(s.touched);
  // The line's centre at wall y = 30 + 25.0004: canvas rows 34 and 35 fully red.
  for (std::uint32_t x = 21; x < 119; ++x) {
    INFO(x);
    CHECK(c.at(x, 34)[0] == 255);
    CHECK(c.at(x, 35)[0] == 255);
    CHECK(c.at(x, 37)[0] == 0);
    CHECK(c.at(x, 32)[0] == 0);
  }
  // Nothing outside the rectangle [20, 120) x [10, 60) of the canvas.
  for (std::uint32_t y = 0; y < c.h; ++y) {
    for (std::uint32_t x = 0; x < c.w; ++x) {
      if (x >= 20 && x < 120 && y >= 10 && y < 60) continue;
      REQUIRE(c.at(x, y)[0] == 0);
    }
  }
  // A canvas the rectangle misses: untouched.
  Canvas far(50, 50);
  CHECK_FALSE(composite_overlay(o, 1000, 1000, far.px.data(), far.w, far.h).touched);
  CHECK(std::all_of(far.px.begin(), far.px.end(), [](std::uint8_t b) { return b == 0; }));
  // Half opacity: half the colour.
  o.opacity = 0.5;
  Canvas half(200, 100);
  composite_overlay(o, 20, 20, half.px.data(), half.w, half.h);
  // (the line's centre is 0.0004 px off the pixel border: coverage 0.9996)
  CHECK(std::abs(int{half.at(60, 34)[0]} - 128) <= 1);
  CHECK(std::abs(int{half.at(60, 35)[0]} - 128) <= 1);
  // Hidden: nothing.
  o.visible = false;
  Canvas hidden(200, 100);
  CHECK(composite_overlay(o, 20, 20, hidden.px.data(), hidden.w, hidden.h).pixels_blended == 0);
}

TEST_CASE("The rasteriser draws a diagonal of the expected length and labels inside their box", "[overlay]") {
  PlotOverlay o = bare(0, 0, 64, 64);
  o.lines.push_back({{0, 255, 0, 255}, 1.0f, {{0, 0}, {65535, 65535}}});
  Canvas c(64, 64);
  composite_overlay(o, 0, 0, c.px.data(), c.w, c.h);
  // Every pixel on the diagonal is mostly covered, none far from it is.
  for (std::uint32_t i = 1; i < 63; ++i) {
    CHECK(c.at(i, i)[1] > 150);
    CHECK(c.at(i, (i + 5) % 64)[1] == 0);
  }
  PlotOverlay t = bare(0, 0, 200, 40);
  t.texts.push_back({"ert", {6553, 6553}, {255, 255, 255, 255}, 2});
  Canvas tc(200, 40);
  const OverlayDrawStats s = composite_overlay(t, 0, 0, tc.px.data(), tc.w, tc.h);
  CHECK(s.pixels_blended > 20);
  // Three glyphs of ~6 x 12 font pixels at scale 2 from (20, 4): all ink in x < 20 + 3*6*2 + 4.
  for (std::uint32_t y = 0; y < tc.h; ++y) {
    for (std::uint32_t x = 0; x < tc.w; ++x) {
      if (tc.at(x, y)[0] != 0) {
        CHECK(x >= 19);
        CHECK(x < 60);
        CHECK(y >= 3);
      }
    }
  }
}
