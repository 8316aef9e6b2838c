// Wall configuration: the shipped configs, every validation rule, and the
// partition of unity of the blend ramps.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include <nlohmann/json.hpp>

#include "common/strict_json.hpp"
#include "common/wall_config.hpp"

using namespace voltune;
using nlohmann::json;

namespace {

std::string config_path(const std::string& name) {
  // Lexical: tests/data need not exist for its parent's parent to be the checkout.
  return (std::filesystem::path(VOLTUNE_TEST_DATA).parent_path().parent_path() / "configs" / name).string();
}

WallConfig load(const std::string& name) {
  auto c = load_wall_config(config_path(name));
  INFO(name << ": " << (c ? "" : c.error().message));
  REQUIRE(c.ok());
  return *c;
}

// local-2x1's geometry, as JSON to mutate.
json two_by_one() {
  return json::parse(R"({
    "name": "t", "wall": {"width": 380, "height": 200},
    "head": {"host": "127.0.0.1", "event_port": 6000, "record_port": 6001},
    "timeouts": {"node_lost_ms": 3000, "heartbeat_ms": 500},
    "nodes": [
      {"id": "left", "host": "127.0.0.1", "bind": "127.0.0.1", "tile": [0, 0, 200, 200],
       "blend": {"left": 0, "right": 20, "top": 0, "bottom": 0}, "monitor": 0},
      {"id": "right", "host": "127.0.0.1", "bind": "127.0.0.1", "tile": [180, 0, 200, 200],
       "blend": {"left": 20, "right": 0, "top": 0, "bottom": 0}, "monitor": 1}]})");
}

// 2x2 tiles of 200x160 overlapping by 20 px in x and in y: 380x300.
json two_by_two() {
  json j = two_by_one();
  j["wall"] = {{"width", 380}, {"height", 300}};
  j["nodes"] = json::array();
  const char* ids[] = {"tl", "tr", "bl", "br"};
  for (int k = 0; k < 4; ++k) {
    const int col = k % 2, row = k / 2;
    j["nodes"].push_back({{"id", ids[k]},
                          {"host", "127.0.0.1"},
                          {"bind", "127.0.0.1"},
                          {"tile", {col * 180, row * 140, 200, 160}},
                          {"blend", {{"left", col == 1 ? 20 : 0}, {"right", col == 0 ? 20 : 0},
                                     {"top", row == 1 ? 20 : 0}, {"bottom", row == 0 ? 20 : 0}}}});
  }
  return j;
}

// The error of a config built by mutating `base`; fails the test if it loads.
std::string error_of(json j) {
  auto c = wall_config_from_json(j, "test.json");
  REQUIRE_FALSE(c.ok());
  return c.error().message;
}

double weight_sum(const WallConfig& c, std::uint32_t x, std::uint32_t y) {
  double sum = 0.0;
  for (const auto& n : c.nodes) sum += blend_weight(n, x, y);
  return sum;
}

// Every pixel of every overlap of `c` (plus one row and one column across
// the whole wall) sums to 1.
void require_partition_of_unity(const WallConfig& c) {
  std::size_t checked = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < c.nodes.size(); ++i) {
    for (std::size_t j = i + 1; j < c.nodes.size(); ++j) {
      const PixelRect& a = c.nodes[i].tile;
      const PixelRect& b = c.nodes[j].tile;
      const std::uint32_t x0 = std::max(a.x, b.x), x1 = std::min(a.x + a.width, b.x + b.width);
      const std::uint32_t y0 = std::max(a.y, b.y), y1 = std::min(a.y + a.height, b.y + b.height);
      for (std::uint32_t y = y0; y < y1; ++y) {
        for (std::uint32_t x = x0; x < x1; ++x) {
          worst = std::max(worst, std::abs(weight_sum(c, x, y) - 1.0));
          ++checked;
        }
      }
    }
  }
  for (std::uint32_t x = 0; x < c.wall_width; ++x) worst = std::max(worst, std::abs(weight_sum(c, x, c.wall_height / 2) - 1.0));
  for (std::uint32_t y = 0; y < c.wall_height; ++y) worst = std::max(worst, std::abs(weight_sum(c, c.wall_width / 2, y) - 1.0));
  CHECK(checked > 0);
  CHECK(worst <= 1e-12);
}

}  // namespace

TEST_CASE("The shipped wall configurations load and have the documented geometry", "[common.wall]") {
  const WallConfig ref = load("powerwall-5x1.json");
  CHECK(ref.name == "powerwall-5x1");
  CHECK(ref.wall_width == 10800);
  CHECK(ref.wall_height == 4096);
  REQUIRE(ref.nodes.size() == 5);
  const std::uint32_t xs[] = {0, 2100, 4200, 6300, 8400};
  for (std::size_t i = 0; i < 5; ++i) {
    CHECK(ref.nodes[i].tile == PixelRect{xs[i], 0, 2400, 4096});
    CHECK(ref.nodes[i].blend.left == (i > 0 ? 300u : 0u));
    CHECK(ref.nodes[i].blend.right == (i < 4 ? 300u : 0u));
    CHECK(ref.nodes[i].host == "display" + std::to_string(i + 1));
    CHECK_FALSE(ref.nodes[i].bind.empty());
  }
  CHECK(ref.head.host == "head");
  CHECK(ref.head.event_port != ref.head.record_port);

  const WallConfig local = load("local-5x1.json");
  CHECK(local.wall_width == 1080);
  CHECK(local.wall_height == 410);
  REQUIRE(local.nodes.size() == 5);
  for (std::size_t i = 0; i < 5; ++i) {
    CHECK(local.nodes[i].tile == PixelRect{xs[i] / 10, 0, 240, 410});
    CHECK(local.nodes[i].bind == "127.0.0.1");
    CHECK(local.nodes[i].id == ref.nodes[i].id);
  }
  CHECK(local.head.host == "127.0.0.1");
  CHECK(local.head.event_port != ref.head.event_port);

  const WallConfig small = load("local-2x1.json");
  CHECK(small.nodes.size() == 2);
  CHECK(small.head.bind == "127.0.0.1");
  // Distinct ports, so a local demo and the tests can run at once.
  CHECK(small.head.event_port != local.head.event_port);
  CHECK(small.head.record_port != local.head.record_port);
}

TEST_CASE("Blend weights of the shipped walls sum to 1 on every overlap pixel", "[common.wall]") {
  for (const char* name : {"powerwall-5x1.json", "local-5x1.json", "local-2x1.json"}) {
    INFO(name);
    require_partition_of_unity(load(name));
  }
  // The small walls everywhere, pixel by pixel.
  for (const char* name : {"local-5x1.json", "local-2x1.json"}) {
    const WallConfig c = load(name);
    double worst = 0.0;
    for (std::uint32_t y = 0; y < c.wall_height; ++y) {
      for (std::uint32_t x = 0; x < c.wall_width; ++x) worst = std::max(worst, std::abs(weight_sum(c, x, y) - 1.0));
    }
    INFO(name);
    CHECK(worst <= 1e-12);
  }
}

TEST_CASE("Blend ramps are linear at pixel centres, 1 outside blend zones, 0 outside the tile", "[common.wall]") {
  const WallConfig c = load("local-2x1.json");  // overlap x 180..199
  const NodeConfig& left = c.nodes[0];
  const NodeConfig& right = c.nodes[1];
  CHECK(blend_weight(left, 0, 0) == 1.0);
  CHECK(blend_weight(left, 179, 100) == 1.0);
  CHECK(blend_weight(left, 180, 100) == Approx(19.5 / 20.0));
  CHECK(blend_weight(left, 199, 100) == Approx(0.5 / 20.0));
  CHECK(blend_weight(left, 200, 100) == 0.0);
  CHECK(blend_weight(right, 179, 100) == 0.0);
  CHECK(blend_weight(right, 180, 100) == Approx(0.5 / 20.0));
  CHECK(blend_weight(right, 199, 100) == Approx(19.5 / 20.0));
  CHECK(blend_weight(right, 200, 100) == 1.0);
  CHECK(blend_weight(right, 379, 199) == 1.0);
  for (std::uint32_t x = 181; x < 200; ++x) CHECK(blend_weight(left, x, 7) < blend_weight(left, x - 1, 7));
}

TEST_CASE("A 2x2 wall blends separably and sums to 1 everywhere", "[common.wall]") {
  auto c = wall_config_from_json(two_by_two(), "2x2");
  INFO((c ? "" : c.error().message));
  REQUIRE(c.ok());
  double worst = 0.0;
  for (std::uint32_t y = 0; y < c->wall_height; ++y) {
    for (std::uint32_t x = 0; x < c->wall_width; ++x) worst = std::max(worst, std::abs(weight_sum(*c, x, y) - 1.0));
  }
  CHECK(worst <= 1e-12);
  // In the corner all four tiles contribute, each the product of its ramps.
  int contributors = 0;
  for (const auto& n : c->nodes) contributors += blend_weight(n, 190, 150) > 0.0 ? 1 : 0;
  CHECK(contributors == 4);
  CHECK(blend_weight(c->nodes[0], 190, 150) == Approx((9.5 / 20.0) * (9.5 / 20.0)));
  require_partition_of_unity(*c);
}

TEST_CASE("Wall configurations round-trip through JSON", "[common.wall]") {
  for (const char* name : {"powerwall-5x1.json", "local-5x1.json", "local-2x1.json"}) {
    const WallConfig c = load(name);
    auto again = wall_config_from_json(json::parse(to_json(c).dump()), name);
    REQUIRE(again.ok());
    CHECK(*again == c);
  }
}

TEST_CASE("tile_view, find_node and the endpoints follow the configuration", "[common.wall]") {
  const WallConfig c = load("local-5x1.json");
  const TileView v = tile_view(c, 2);
  CHECK(v.wall_width == 1080);
  CHECK(v.wall_height == 410);
  CHECK(v.tile == PixelRect{420, 0, 240, 410});
  CHECK(validate(v).ok());
  auto i = find_node(c, "right");
  REQUIRE(i.ok());
  CHECK(*i == 4);
  auto missing = find_node(c, "nowhere");
  REQUIRE_FALSE(missing.ok());
  CHECK_THAT(missing.error().message, Catch::Contains("'nowhere'") && Catch::Contains("left-centre"));
  CHECK(head_event_bind_endpoint(c) == "tcp://127.0.0.1:5560");
  CHECK(head_record_bind_endpoint(c) == "tcp://127.0.0.1:5561");
  CHECK(node_event_connect_endpoint(c, 0) == "tcp://127.0.0.1:0;127.0.0.1:5560");
  CHECK(node_record_connect_endpoint(c, 1) == "tcp://127.0.0.1:0;127.0.0.1:5561");
  WallConfig v6 = c;
  v6.head.host = v6.head.bind = "::1";
  CHECK(head_event_bind_endpoint(v6) == "tcp://[::1]:5560");
}

TEST_CASE("head.bind defaults to head.host, timeouts and blend are optional", "[common.wall]") {
  json j = two_by_one();
  j.erase("timeouts");
  j["nodes"][0]["blend"].erase("left");
  j["nodes"][1].erase("monitor");
  auto c = wall_config_from_json(j, "t");
  REQUIRE(c.ok());
  CHECK(c->head.bind == "127.0.0.1");
  CHECK(c->timeouts == Timeouts{});
  CHECK(c->nodes[1].monitor == 0);
}

TEST_CASE("Wall validation names the field and what is wrong", "[common.wall]") {
  using Mutation = std::function<void(json&)>;
  struct Case {
    const char* what;
    Mutation mutate;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
      {"wall width 0", [](json& j) { j["wall"]["width"] = 0; }, {"test.json: wall.width", "out of range"}},
      {"wall too high", [](json& j) { j["wall"]["height"] = 65537; }, {"wall.height"}},
      {"wall width float", [](json& j) { j["wall"]["width"] = 380.0; }, {"wall.width: must be a non-negative integer"}},
      {"no name", [](json& j) { j.erase("name"); }, {"name: missing"}},
      {"unknown top-level key", [](json& j) { j["walls"] = 1; }, {"walls: unknown key"}},
      {"unknown node key", [](json& j) { j["nodes"][0]["blnd"] = 1; }, {"nodes[0].blnd: unknown key"}},
      {"tile past the right edge", [](json& j) { j["nodes"][1]["tile"][2] = 201; },
       {"nodes[1].tile: extends past the wall's right edge (180+201 > 380)"}},
      {"tile past the bottom edge", [](json& j) { j["nodes"][0]["tile"][3] = 201; },
       {"nodes[0].tile: extends past the wall's bottom edge (0+201 > 200)"}},
      {"empty tile", [](json& j) { j["nodes"][0]["tile"][2] = 0; }, {"nodes[0].tile: must not be empty"}},
      {"tile of 3 numbers", [](json& j) { j["nodes"][0]["tile"] = {0, 0, 200}; }, {"nodes[0].tile: must be [x, y, width, height]"}},
      {"tile negative", [](json& j) { j["nodes"][0]["tile"][0] = -1; }, {"nodes[0].tile[0]"}},
      {"tile not numbers", [](json& j) { j["nodes"][0]["tile"][1] = "0"; }, {"nodes[0].tile[1]"}},
      {"empty id", [](json& j) { j["nodes"][0]["id"] = ""; }, {"nodes[0].id: must not be empty"}},
      {"id 'all' is the broadcast topic", [](json& j) { j["nodes"][0]["id"] = "all"; }, {"nodes[0].id", "not a node id"}},
      {"id with a space", [](json& j) { j["nodes"][1]["id"] = "a b"; }, {"nodes[1].id"}},
      {"duplicate id", [](json& j) { j["nodes"][1]["id"] = "left"; }, {"nodes[1].id: 'left' is already the id of nodes[0]"}},
      {"missing bind", [](json& j) { j["nodes"][0].erase("bind"); }, {"nodes[0].bind: missing"}},
      {"wildcard bind", [](json& j) { j["nodes"][1]["bind"] = "0.0.0.0"; }, {"nodes[1].bind", "wildcard"}},
      {"wildcard head bind", [](json& j) { j["head"]["bind"] = "*"; }, {"head.bind", "wildcard"}},
      {"empty host", [](json& j) { j["nodes"][0]["host"] = ""; }, {"nodes[0].host"}},
      {"port 0", [](json& j) { j["head"]["event_port"] = 0; }, {"head.event_port", "out of range [1, 65535]"}},
      {"port too large", [](json& j) { j["head"]["record_port"] = 65536; }, {"head.record_port"}},
      {"same ports", [](json& j) { j["head"]["record_port"] = 6000; }, {"head.record_port: must differ from head.event_port"}},
      {"no nodes", [](json& j) { j["nodes"] = json::array(); }, {"nodes: a wall needs at least one node"}},
      {"nodes not an array", [](json& j) { j["nodes"] = json::object(); }, {"nodes: must be an array"}},
      {"node not an object", [](json& j) { j["nodes"][1] = 3; }, {"nodes[1]: must be a JSON object"}},
      {"timeout 0", [](json& j) { j["timeouts"]["node_lost_ms"] = 0; }, {"timeouts.node_lost_ms"}},
      {"heartbeat 0", [](json& j) { j["timeouts"]["heartbeat_ms"] = 0; }, {"timeouts.heartbeat_ms"}},
      {"heartbeat slower than loss", [](json& j) { j["timeouts"]["heartbeat_ms"] = 3000; }, {"timeouts.heartbeat_ms", "node_lost_ms"}},
      {"monitor negative", [](json& j) { j["nodes"][0]["monitor"] = -1; }, {"nodes[0].monitor"}},
      {"overlap blended on one side only", [](json& j) { j["nodes"][1]["blend"]["left"] = 0; },
       {"nodes[0] 'left' and nodes[1] 'right' overlap at x 180..199, y 0..199", "nodes[1].blend.left is 0", "both must be 20"}},
      {"overlap with the wrong width", [](json& j) { j["nodes"][0]["blend"]["right"] = 10; },
       {"overlap at x 180..199, y 0..199", "nodes[0].blend.right is 10"}},
      {"one tile inside another", [](json& j) { j["nodes"][1]["tile"] = {10, 10, 50, 50}; },
       {"nodes[0] 'left' and nodes[1] 'right' overlap at x 10..59, y 10..59", "no blend zone"}},
      {"the same tile twice", [](json& j) { j["nodes"][1]["tile"] = {0, 0, 200, 200}; }, {"overlap at x 0..199, y 0..199", "no blend zone"}},
      {"ramps wider than the tile", [](json& j) { j["nodes"][0]["blend"]["left"] = 190; },
       {"nodes[0].blend: left + right (190 + 20) exceeds the tile width 200"}},
      {"ramps higher than the tile", [](json& j) { j["nodes"][0]["blend"]["top"] = 150; j["nodes"][0]["blend"]["bottom"] = 60; },
       {"nodes[0].blend: top + bottom (150 + 60) exceeds the tile height 200"}},
      {"ramp at the wall's edge", [](json& j) { j["nodes"][0]["blend"]["left"] = 20; },
       {"nodes[0].blend.left: 20 px ramp, but no tile overlaps 'left' at its left edge"}},
      {"ramp without a partner below", [](json& j) { j["nodes"][1]["blend"]["bottom"] = 5; }, {"nodes[1].blend.bottom"}},
  };
  for (const auto& c : cases) {
    json j = two_by_one();
    c.mutate(j);
    const std::string message = error_of(j);
    INFO(c.what << ": " << message);
    CHECK(message.rfind("test.json: ", 0) == 0);
    for (const auto& e : c.expect) CHECK_THAT(message, Catch::Contains(e));
  }
}

TEST_CASE("Wall pixels that no tile covers are named", "[common.wall]") {
  json j = two_by_one();
  j["wall"]["width"] = 400;
  j["nodes"][1]["tile"] = {210, 0, 190, 200};
  j["nodes"][0]["blend"]["right"] = 0;
  j["nodes"][1]["blend"]["left"] = 0;
  CHECK_THAT(error_of(j), Catch::Contains("wall pixels x 200..209, y 0..199 not covered"));

  json k = two_by_one();
  k["wall"]["height"] = 210;  // a strip below both tiles
  CHECK_THAT(error_of(k), Catch::Contains("wall pixels x 0..379, y 200..209 not covered"));
}

TEST_CASE("Loading a wall file reports unreadable and invalid files by path", "[common.wall]") {
  auto missing = load_wall_config("/nonexistent/wall.json");
  REQUIRE_FALSE(missing.ok());
  CHECK_THAT(missing.error().message, Catch::Contains("/nonexistent/wall.json"));

  const auto dir = std::filesystem::temp_directory_path();
  const auto bad = (dir / "voltune_bad_wall.json").string();
  {
    std::ofstream out(bad);
    out << "{\"name\": \"x\", ";
  }
  auto broken = load_wall_config(bad);
  REQUIRE_FALSE(broken.ok());
  CHECK_THAT(broken.error().message, Catch::Contains(bad) && Catch::Contains("not valid JSON"));
  std::filesystem::remove(bad);

  auto not_object = wall_config_from_json(json::array(), "arr.json");
  REQUIRE_FALSE(not_object.ok());
  CHECK_THAT(not_object.error().message, Catch::Contains("arr.json: must be a JSON object"));
}

TEST_CASE("Node ids are topic-safe", "[common.wall]") {
  CHECK(is_valid_node_id("left-centre"));
  CHECK(is_valid_node_id("node_3.a"));
  CHECK_FALSE(is_valid_node_id(""));
  CHECK_FALSE(is_valid_node_id("all"));
  CHECK_FALSE(is_valid_node_id("a/b"));
  CHECK_FALSE(is_valid_node_id(std::string(65, 'a')));
}

TEST_CASE("Ports in the local port range are warned about, naming the range and the fix", "[common.wall]") {
  WallConfig c = load("local-2x1.json");
  const std::pair<std::uint16_t, std::uint16_t> range{32768, 60999};
  CHECK(port_warnings(c, range).empty());  // 5570/5571
  c.head.record_port = 40001;
  const auto w = port_warnings(c, range);
  REQUIRE(w.size() == 1);
  CHECK_THAT(w[0], Catch::Contains("head.record_port 40001 lies in this machine's local port range 32768-60999") &&
                       Catch::Contains("use ports below 32768 or above 60999"));
  c.head.event_port = 60999;  // the range's edges are in it
  CHECK(port_warnings(c, range).size() == 2);
  CHECK(port_warnings(c, std::nullopt).empty());  // no range known: nothing to say
  // Every shipped wall keeps both head ports below Debian's default range.
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(config_path("local-2x1.json")).parent_path())) {
    auto wall = load_wall_config(entry.path().string());
    if (!wall) continue;  // session scripts and views share the folder
    INFO(entry.path().string());
    CHECK(port_warnings(*wall, range).empty());
  }
}

TEST_CASE("limits.max_volume_mb is read, range-checked and written back, and unset it is half the memory", "[common.wall]") {
  WallConfig c = load("local-2x1.json");
  CHECK_FALSE(c.max_volume_mb.has_value());
  CHECK(volume_byte_limit(c) > (std::uint64_t{64} << 20));  // half of any machine that runs the tests
  json j = to_json(c);
  CHECK_FALSE(j.contains("limits"));
  j["limits"] = {{"max_volume_mb", 512}};
  auto with = wall_config_from_json(j, "w");
  REQUIRE(with.ok());
  CHECK(*with->max_volume_mb == 512);
  CHECK(volume_byte_limit(*with) == (std::uint64_t{512} << 20));
  CHECK(to_json(*with)["limits"]["max_volume_mb"] == 512);
  for (const json& bad : {json{{"max_volume_mb", 0}}, json{{"max_volume_mb", -1}}, json{{"max_volume_mb", "1"}},
                          json{{"max_mb", 1}}}) {
    j["limits"] = bad;
    auto r = wall_config_from_json(j, "w");
    INFO(bad.dump());
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains("limits"));
  }
}

TEST_CASE("A file of another kind passed as a wall file is named as what it is", "[common.wall]") {
  const json script = {{"volume", "sphere:16"}, {"steps", json::array({{{"name", "s"}, {"frames", 1}}})}};
  auto r = wall_config_from_json(script, "x.json");
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.error().message, Catch::Contains("x.json: this is a session script, not a wall file"));
  const json views = {{"volume", "sphere:16"}, {"views", json::array()}};
  auto v = wall_config_from_json(views, "v.json");
  REQUIRE_FALSE(v.ok());
  CHECK_THAT(v.error().message, Catch::Contains("this is a views file, not a wall file"));
  CHECK(json_file_kind(to_json(load("local-2x1.json"))) == "a wall file");
  CHECK(json_file_kind(json{{"points", json::array()}}) == "a transfer function");
  CHECK(json_file_kind(json::parse(R"([{"Name": "p", "RGBPoints": [0, 0, 0, 0]}])")) == "a ParaView preset file");
  CHECK(json_file_kind(json{{"anything", 1}}).empty());
}
