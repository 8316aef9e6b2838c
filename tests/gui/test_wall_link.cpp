// The GUI's wall link against a fake display node speaking the protocol over
// loopback: input that arrives while a frame is on the wall is coalesced into
// one state for the next frame (never queued), records reach the plot and
// preview tiles the canvas, and update() never blocks.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <optional>
#include <set>
#include <thread>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <zmq.hpp>

#include "head/gui/wall_link.hpp"
#include "common/transfer_function.hpp"
#include "head/wall/session_script.hpp"
#include "tests/support/ports.hpp"
#include "tests/wall/fake_peers.hpp"

using namespace voltune;
using namespace voltune::gui;
using voltune::test::FakeNode;
using voltune::test::of_type;
using Clock = std::chrono::steady_clock;

namespace {

WallConfig one_node_wall() {
  const auto ports = voltune::test::free_ports(2);
  const std::uint16_t events = ports[0], records = ports[1];
  nlohmann::json j = {{"name", "link-test"},
                      {"wall", {{"width", 100}, {"height", 50}}},
                      {"head", {{"host", "127.0.0.1"}, {"event_port", events}, {"record_port", records}}},
                      {"timeouts", {{"node_lost_ms", 5000}, {"heartbeat_ms", 100}}},
                      {"nodes", {{{"id", "n0"}, {"host", "127.0.0.1"}, {"bind", "127.0.0.1"}, {"tile", {0, 0, 100, 50}}}}}};
  auto w = wall_config_from_json(j, "test wall");
  REQUIRE(w);
  return *w;
}

// Runs the GUI side until `done` holds (or the timeout), receiving on the fake node each time.
template <class F>
bool pump_until(WallLink& link, FakeNode& node, std::vector<protocol::AnyMessage>& seen, F done,
                std::chrono::milliseconds timeout = std::chrono::milliseconds(10'000)) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    link.update(64);
    for (auto& m : node.receive()) seen.push_back(std::move(m));
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

}  // namespace

TEST_CASE("Input during a frame is coalesced into one state for the next frame, records and tiles arrive",
          "[gui.link]") {
  const WallConfig wall = one_node_wall();
  pcp::PcpModel model;
  protocol::State initial;
  initial.volume = "ml:16";
  initial.transfer_function = *preset_transfer_function("ml");
  initial.camera = camera_at({0.0, 0.0, 1.0}, Box{});
  auto opened = WallLink::open(wall, initial, model, 64);
  REQUIRE(opened);
  WallLink& link = **opened;
  FakeNode node(wall, "n0");
  std::vector<protocol::AnyMessage> seen;

  // Join: hello until welcomed (a daemon repeats it: PUB drops what goes out
  // before the subscription is live), then a heartbeat naming the head's session.
  std::optional<protocol::Welcome> welcome;
  const auto t0 = Clock::now();
  while (!welcome && Clock::now() - t0 < std::chrono::seconds(10)) {
    node.send(protocol::Hello{"n0", 4242, "fake device", protocol::kProtocolVersion, {}, protocol::new_token()});
    pump_until(link, node, seen, [&] { return !of_type<protocol::Welcome>(seen).empty(); },
               std::chrono::milliseconds(100));
    if (auto w = of_type<protocol::Welcome>(seen); !w.empty()) welcome = w.front();
  }
  REQUIRE(welcome);
  node.send(protocol::Heartbeat{"n0", welcome->head_session, 1, 0});
  REQUIRE(pump_until(link, node, seen, [&] { return !of_type<protocol::Frame>(seen).empty(); }));
  const protocol::Frame first = of_type<protocol::Frame>(seen).front();
  CHECK(first.frame_id == 1);
  CHECK(first.want_image == protocol::ImageRequest::Preview);
  CHECK(first.preview_width == 64);
  // The GUI's view of the node catches up with the next hand-over.
  CHECK(pump_until(link, node, seen, [&] { return link.nodes()[0].live; }));

  // Twelve camera moves and a parameter change while frame 1 is on the wall:
  // nothing goes out, whatever the GUI does meanwhile.
  seen.clear();
  Camera last;
  for (int i = 0; i < 12; ++i) {
    last = camera_at({10.0 * i, 5.0, 1.0}, Box{});
    link.set_camera(last);
    const auto before = Clock::now();
    link.update(64);
    CHECK(Clock::now() - before < std::chrono::milliseconds(50));  // never waits for the wall
  }
  RenderParams p;
  p.sample_dist = 2.0;
  link.set_params(p);
  for (int i = 0; i < 20; ++i) {
    link.update(64);
    for (auto& m : node.receive()) seen.push_back(std::move(m));
  }
  std::set<std::uint64_t> seqs;
  for (const auto& s : of_type<protocol::State>(seen)) seqs.insert(s.state_seq);
  CHECK(seqs.size() <= 1);  // at most the periodic re-broadcast of the current state
  CHECK(of_type<protocol::Frame>(seen).empty());
  CHECK(link.change_pending());

  // Frame 1 done, with its record and preview tile.
  MetricRecord r;
  r.node = "n0";
  r.frame_id = 1;
  r.time_ms = 3.0;
  r.frame_ms = 4.0;
  // What frame 1 was asked with: the head takes no record that says otherwise.
  r.volume = initial.volume;
  r.transfer_function = initial.transfer_function.name;
  r.camera = initial.camera;
  r.view = {100, 50, {0, 0, 100, 50}};
  const std::string session = welcome->head_session;
  node.send(protocol::FrameDone{"n0", session, 1, 1, 4.0});
  node.send(protocol::Record{"n0", session, 1, r});
  ImageRGBA8 img(64, 32);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = 200;
  protocol::TileImage tile;
  tile.node = "n0";
  tile.head_session = session;
  tile.frame_id = 1;
  tile.width = 64;
  tile.height = 32;
  tile.data = encode_png(img);
  node.send(tile);
  seen.clear();
  REQUIRE(pump_until(link, node, seen, [&] { return !of_type<protocol::Frame>(seen).empty(); }));
  REQUIRE(pump_until(link, node, seen, [&] { return model.lines().size() == 1 && link.preview().node_frames[0] == 1; }));

  // Exactly one new state, carrying the last camera and the parameters, then frame 2 with it.
  const auto states = of_type<protocol::State>(seen);
  std::set<std::uint64_t> new_seqs;
  for (const auto& s : states) new_seqs.insert(s.state_seq);
  REQUIRE(new_seqs.size() == 1);
  const protocol::State& sent = states.back();
  CHECK(sent.camera.eye == last.eye);
  CHECK(sent.params.sample_dist == 2.0);
  const protocol::Frame second = of_type<protocol::Frame>(seen).front();
  CHECK(second.frame_id == 2);
  CHECK(second.state_seq == sent.state_seq);
  CHECK(link.stats().state_broadcasts == 2);  // the initial one and the coalesced one
  CHECK(link.stats().last_coalesced == 13);
  CHECK(link.stats().frames_done == 1);
  CHECK(link.stats().full_frames == 1);
  CHECK_FALSE(link.change_pending());
  REQUIRE(link.record("n0", 1) != nullptr);
  CHECK(link.record("n0", 1)->time_ms == 3.0);
  CHECK(link.nodes()[0].frame_ms == 4.0);
  ImageRGBA8 picture;
  REQUIRE(link.take_preview(picture));
  CHECK(picture.at(10, 10)[0] == 200);
  CHECK_FALSE(link.take_preview(picture));  // unchanged since

  // Capture reference: the command goes out with the next frame.
  link.capture_reference();
  node.send(protocol::FrameDone{"n0", session, 2, sent.state_seq, 4.0});
  seen.clear();
  REQUIRE(pump_until(link, node, seen, [&] { return !of_type<protocol::Frame>(seen).empty(); }));
  const auto commands = of_type<protocol::Command>(seen);
  REQUIRE(commands.size() == 1);
  CHECK(commands[0].command == protocol::CommandKind::CaptureReference);
  CHECK(pump_until(link, node, seen, [&] { return link.reference_frame().has_value(); }));
  CHECK(link.reference_frame() == std::uint64_t{3});
}
