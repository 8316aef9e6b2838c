// The plot on the wall (issue 16): the head sends the overlay to the nodes
// it picks; each draws its part over its tile. Real daemons over loopback:
// the tiles a node sends back equal its plain tile with the same overlay
// composited here (it lands where the head says), other nodes are unchanged,
// hiding takes effect at the next frame, and a node that showed the plot can
// be lost and come back (with the plot) without stopping the session.
#include <catch2/catch.hpp>

#include <chrono>
#include <map>
#include <string>

#include "common/overlay_raster.hpp"
#include "head/wall/session_script.hpp"
#include "tests/wall/wall_fixture.hpp"

using namespace voltune;
using namespace voltune::test;
using std::chrono::milliseconds;

namespace {

constexpr milliseconds kJoin{60'000};

// The full tiles of one frame by node.
std::map<std::string, protocol::TileImage> tiles_of(const TestWall& w, std::uint64_t frame_id) {
  std::map<std::string, protocol::TileImage> out;
  for (const auto& image : w.images) {
    if (image.frame_id == frame_id && image.kind == protocol::ImageKind::Full) out[image.node] = image;
  }
  return out;
}

PlotOverlay test_overlay(std::int32_t x, std::int32_t y, std::uint32_t width, std::uint32_t height) {
  PlotOverlay o;
  o.visible = true;
  o.x = x;
  o.y = y;
  o.width = width;
  o.height = height;
  o.opacity = 0.9;
  o.background = {10, 10, 20, 200};
  o.lines.push_back({{255, 80, 40, 255}, 2.0f, {{0, 0}, {65535, 65535}}});
  o.lines.push_back({{40, 200, 255, 255}, 1.0f, {{0, 50000}, {30000, 10000}, {65535, 40000}}});
  o.texts.push_back({"time_ms", {2000, 2000}, {230, 230, 230, 255}, 1});
  return o;
}

// Pixels of a tile that differ from another, and whether all of them lie in
// the wall rectangle [x0, x1) x [y0, y1).
struct Change {
  std::size_t pixels = 0;
  bool all_inside = true;
};
Change changed(const protocol::TileImage& a, const protocol::TileImage& b, const PixelRect& tile, std::int64_t x0,
               std::int64_t y0, std::int64_t x1, std::int64_t y1) {
  Change c;
  for (std::uint32_t y = 0; y < a.height; ++y) {
    for (std::uint32_t x = 0; x < a.width; ++x) {
      const std::size_t i = 4 * (std::size_t{y} * a.width + x);
      if (std::equal(a.data.begin() + static_cast<std::ptrdiff_t>(i), a.data.begin() + static_cast<std::ptrdiff_t>(i + 4),
                     b.data.begin() + static_cast<std::ptrdiff_t>(i))) continue;
      ++c.pixels;
      const std::int64_t wx = tile.x + x, wy = tile.y + y;
      if (wx < x0 || wx >= x1 || wy < y0 || wy >= y1) c.all_inside = false;
    }
  }
  return c;
}

}  // namespace

TEST_CASE("The plot overlay lands where the head says on the nodes it picks and nowhere else", "[wall]") {
  TestWall w(3, 96, 72, 8);
  w.start_daemons();
  auto session = w.open_session();
  protocol::State state = demo_state("jet:96x48x48", 25, 15, w.wall);
  REQUIRE(session->set_state(state).ok());
  REQUIRE(session->wait_for_nodes(kJoin));
  const auto frame = [&] {
    const FrameOutcome out = session->run_frame(protocol::ImageRequest::Full);
    session->pump(milliseconds(300));
    return out;
  };
  const std::uint64_t plain_id = frame().frame_id;
  const auto plain = tiles_of(w, plain_id);
  REQUIRE(plain.size() == 3);
  const auto tile_of = [&](const std::string& id) {
    for (const NodeConfig& n : w.wall.nodes) if (n.id == id) return n.tile;
    FAIL("no node " << id);
    return PixelRect{};
  };

  // Inside n0's tile only.
  const PlotOverlay inside = test_overlay(10, 8, 60, 40);
  REQUIRE(session->set_overlay({"n0"}, inside).ok());
  const FrameOutcome with = frame();
  CHECK(with.done.size() == 3);
  auto shown = tiles_of(w, with.frame_id);
  REQUIRE(shown.size() == 3);
  Change c0 = changed(shown["n0"], plain.at("n0"), tile_of("n0"), 10, 8, 70, 48);
  CHECK(c0.pixels > 1000);  // the panel under the plot covers 60 x 40
  CHECK(c0.all_inside);
  // Exactly the plain tile with the overlay composited here.
  protocol::TileImage expect = plain.at("n0");
  composite_overlay(inside, tile_of("n0").x, tile_of("n0").y, expect.data.data(), expect.width, expect.height);
  CHECK(shown["n0"].data == expect.data);
  CHECK(shown["n1"].data == plain.at("n1").data);
  CHECK(shown["n2"].data == plain.at("n2").data);

  // Across the n0/n1 border on both: each shows its part.
  const PlotOverlay across = test_overlay(60, 20, 70, 40);
  REQUIRE(session->set_overlay({"n0", "n1"}, across).ok());
  shown = tiles_of(w, frame().frame_id);
  for (const std::string id : {"n0", "n1"}) {
    INFO(id);
    protocol::TileImage e = plain.at(id);
    composite_overlay(across, tile_of(id).x, tile_of(id).y, e.data.data(), e.width, e.height);
    CHECK(shown[id].data == e.data);
    CHECK(changed(shown[id], plain.at(id), tile_of(id), 60, 20, 130, 60).all_inside);
  }
  CHECK(shown["n2"].data == plain.at("n2").data);

  // Unknown nodes are refused, nothing changes.
  CHECK_FALSE(session->set_overlay({"n7"}, across).ok());

  // n0 hidden (only n1 keeps it): its next frame is its plain tile again.
  REQUIRE(session->set_overlay({"n1"}, across).ok());
  shown = tiles_of(w, frame().frame_id);
  CHECK(shown["n0"].data == plain.at("n0").data);
  CHECK_FALSE(shown["n1"].data == plain.at("n1").data);

  // The node showing the plot is lost: the wall goes on without it; back, it
  // shows the plot again (sent with its welcome).
  w.daemons->kill_node(1);
  const FrameOutcome without = frame();
  CHECK(without.lost == std::vector<std::string>{"n1"});
  CHECK(without.done.size() == 2);
  REQUIRE(w.daemons->restart_node(1).ok());
  REQUIRE(session->wait_for_nodes(kJoin));
  shown = tiles_of(w, frame().frame_id);
  REQUIRE(shown.count("n1") == 1);
  protocol::TileImage e1 = plain.at("n1");
  composite_overlay(across, tile_of("n1").x, tile_of("n1").y, e1.data.data(), e1.width, e1.height);
  CHECK(shown["n1"].data == e1.data);
  CHECK_FALSE(w.validation_reported());
}

TEST_CASE("Session scripts read plot_on plot_rect and plot_opacity and name bad values", "[wall]") {
  const nlohmann::json j = nlohmann::json::parse(R"({"volume": "sphere:16", "plot_on": ["a"],
      "plot_rect": [4, -6, 44, 30], "plot_opacity": 0.5,
      "steps": [{"frames": 2}, {"frames": 1, "plot_on": []}]})");
  auto ok = session_script_from_json(j, "s.json");
  INFO((ok ? std::string() : ok.error().message));
  REQUIRE(ok);
  CHECK(ok->plot_on == std::vector<std::string>{"a"});
  REQUIRE(ok->plot_rect);
  CHECK(ok->plot_rect->y == -6);
  CHECK(ok->plot_rect->width == 44);
  CHECK(ok->plot_opacity == 0.5);
  CHECK_FALSE(ok->steps[0].plot_on.has_value());
  REQUIRE(ok->steps[1].plot_on.has_value());
  CHECK(ok->steps[1].plot_on->empty());
  const auto bad = [&](const char* key, nlohmann::json value) {
    nlohmann::json b = j;
    b[key] = std::move(value);
    auto s = session_script_from_json(b, "s.json");
    REQUIRE_FALSE(s);
    return s.error().message;
  };
  CHECK_THAT(bad("plot_rect", {1, 2, 0, 3}), Catch::Contains("s.json.plot_rect: must be [x, y, width, height]"));
  CHECK_THAT(bad("plot_rect", {1.5, 2, 3, 3}), Catch::Contains("s.json.plot_rect"));
  CHECK_THAT(bad("plot_opacity", 2), Catch::Contains("s.json.plot_opacity: must be a number in [0, 1]"));
  CHECK_THAT(bad("plot_on", "a"), Catch::Contains("s.json.plot_on: must be an array of node ids"));
  CHECK_THAT(bad("plot_on", {"a", 3}), Catch::Contains("s.json.plot_on[1]: must be a node id"));
}
