#include "tests/wall/wall_fixture.hpp"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/camera.hpp"
#include "common/net/curve.hpp"
#include "common/transfer_function.hpp"
#include "common/volume_io.hpp"
#include "tests/support/ports.hpp"

namespace voltune::test {

namespace {

}  // namespace

TestWall::TestWall(std::size_t nodes, std::uint32_t tile_w, std::uint32_t tile_h, std::uint32_t blend, bool curve,
                   std::uint32_t node_lost_ms) {
  static std::atomic<int> counter{0};
  dir = (std::filesystem::temp_directory_path() /
         ("voltune_wall_" + std::to_string(getpid()) + "_" + std::to_string(counter++)))
            .string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  nlohmann::json j;
  j["name"] = "test-" + std::to_string(nodes) + "x1";
  const std::uint32_t wall_w = static_cast<std::uint32_t>(nodes) * (tile_w - blend) + blend;
  j["wall"] = {{"width", wall_w}, {"height", tile_h}};
  const auto ports = free_ports(2);  // outside the local port range, where nothing connects to itself
  const std::uint16_t events_port = ports[0], records_port = ports[1];
  j["head"] = {{"host", "127.0.0.1"}, {"bind", "127.0.0.1"}, {"event_port", events_port}, {"record_port", records_port}};
  j["timeouts"] = {{"node_lost_ms", node_lost_ms}, {"heartbeat_ms", 200}};
  for (std::size_t i = 0; i < nodes; ++i) {
    const std::uint32_t x = static_cast<std::uint32_t>(i) * (tile_w - blend);
    j["nodes"].push_back({{"id", "n" + std::to_string(i)},
                          {"host", "127.0.0.1"},
                          {"bind", "127.0.0.1"},
                          {"tile", {x, 0, tile_w, tile_h}},
                          {"blend", {{"left", i > 0 ? blend : 0}, {"right", i + 1 < nodes ? blend : 0}, {"top", 0}, {"bottom", 0}}},
                          {"monitor", 0}});
  }
  if (curve) {
    const auto keys = [this](const std::string& name) {
      const auto [pub, sec] = net::generate_keypair();
      REQUIRE(net::write_secret_key(dir + "/" + name + ".secret", sec).ok());
      return nlohmann::json{{"public", pub}, {"secret_file", name + ".secret"}};
    };
    j["head"]["curve"] = keys("head");
    for (auto& n : j["nodes"]) n["curve"] = keys(n["id"].get<std::string>());
  }
  wall_path = dir + "/wall.json";
  file = j;
  set("name", j["name"]);
}

void TestWall::set(const std::string& key, const nlohmann::json& value) {
  if (key.starts_with("timeouts.")) file["timeouts"][key.substr(9)] = value;
  else file[key] = value;
  std::ofstream(wall_path) << file.dump(2);
  auto loaded = load_wall_config(wall_path);
  if (!loaded) FAIL(loaded.error().message);
  wall = *loaded;
}

TestWall::~TestWall() {
  daemons.reset();
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

void TestWall::start_daemons() { start_daemons_on(wall_path); }

void TestWall::start_daemons_on(const std::string& daemon_wall_path, const std::vector<std::string>& extra) {
  LocalWallOptions options;
  options.log_dir = dir + "/logs";
  options.extra_args = {"--validate", "--reference-cache", "none"};
  options.extra_args.insert(options.extra_args.end(), extra.begin(), extra.end());
  auto daemon_wall = load_wall_config(daemon_wall_path);
  if (!daemon_wall) FAIL(daemon_wall.error().message);
  auto started = LocalWall::start(daemon_wall_path, *daemon_wall, options);
  if (!started) FAIL(started.error().message);
  daemons = std::move(started).value();
}

std::string TestWall::write_wall_file(const std::string& name, const nlohmann::json& j) const {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << j.dump(2);
  return path;
}

bool TestWall::wait_for_log(const std::string& id, const std::string& text, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (log_of(id).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return log_of(id).find(text) != std::string::npos;
}

std::unique_ptr<WallSession> TestWall::open_session() {
  SessionSinks sinks;
  sinks.record = [this](const MetricRecord& r) { records.push_back(r); };
  sinks.tile_image = [this](const protocol::TileImage& image) { images.push_back(image); };
  sinks.log = [this](const std::string& node, const std::string& event) { events.push_back(node + ": " + event); };
  auto session = WallSession::open(wall, sinks);
  if (!session) FAIL(session.error().message);
  return std::move(session).value();
}

std::string TestWall::log_of(const std::string& id) const {
  std::ifstream in(dir + "/logs/" + id + ".log");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool TestWall::validation_reported() const {
  for (const auto& n : wall.nodes) {
    if (log_of(n.id).find("[vulkan validation]") != std::string::npos) return true;
  }
  return false;
}

protocol::State demo_state(const std::string& volume, double azimuth, double elevation, const WallConfig& wall) {
  (void)wall;
  auto v = load_volume(volume);
  if (!v) FAIL(v.error().message);
  protocol::State s;
  s.volume = volume;
  s.camera = orbit_camera(centred_box(v->extent()), azimuth, elevation, 0.6);
  s.transfer_function = *preset_transfer_function(default_preset_for(volume));
  s.reference_params = reference_params(s.params);
  return s;
}

}  // namespace voltune::test
