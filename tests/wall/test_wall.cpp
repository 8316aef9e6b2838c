#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>
#include <zmq.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "common/camera.hpp"
#include "common/statistics.hpp"
#include "common/volume_io.hpp"
#include "display/gpu_context.hpp"
#include "display/raycaster.hpp"
#include "head/wall/image.hpp"
#include "tests/wall/wall_fixture.hpp"

using namespace voltune;
using namespace voltune::test;
using std::chrono::milliseconds;

namespace {

constexpr milliseconds kJoin{60'000};

// Every (node, frame) pair of the records, and how often.
std::map<std::pair<std::string, std::uint64_t>, int> record_counts(const std::vector<MetricRecord>& records) {
  std::map<std::pair<std::string, std::uint64_t>, int> counts;
  for (const auto& r : records) ++counts[{r.node, r.frame_id}];
  return counts;
}

}  // namespace

TEST_CASE("Five daemons assemble the wall of a single render, a record per node and frame", "[wall]") {
  TestWall w(5, 96, 72, 12);
  w.start_daemons();
  auto session = w.open_session();
  const std::string volume = "jet:96x48x48";
  protocol::State state = demo_state(volume, 25, 15, w.wall);
  REQUIRE(session->set_state(state).ok());
  REQUIRE(session->wait_for_nodes(kJoin));
  const int frames = 6;
  std::vector<double> overhead;
  for (int f = 1; f <= frames; ++f) {
    state.camera = orbit_camera(centred_box(load_volume(volume)->extent()), 25 + 5 * f, 15, 0.6);
    REQUIRE(session->set_state(state).ok());
    const auto want = f == frames ? protocol::ImageRequest::Full : protocol::ImageRequest::None;
    const FrameOutcome out = session->run_frame(want);
    CHECK(out.lost.empty());
    CHECK(out.done.size() == 5);
    overhead.push_back(out.lock_overhead_ms);
  }
  const auto missing = session->drain_records(frames, milliseconds(10'000));
  session->pump(milliseconds(300));
  CHECK(missing.empty());
  // Exactly one record per node and frame, frame ids 1..6 on every node.
  const auto counts = record_counts(w.records);
  CHECK(counts.size() == 5u * frames);
  for (const auto& [key, n] : counts) {
    INFO(key.first << " frame " << key.second);
    CHECK(n == 1);
    CHECK(key.second >= 1);
    CHECK(key.second <= static_cast<std::uint64_t>(frames));
  }
  // The assembled wall equals one render of the whole wall with the same state.
  WallImage assembled(w.wall.wall_width, w.wall.wall_height);
  for (const auto& image : w.images) {
    if (image.frame_id == static_cast<std::uint64_t>(frames)) REQUIRE(assembled.add(w.wall, image).ok());
  }
  REQUIRE(assembled.complete());
  GpuOptions gpu_options;
  gpu_options.validation = true;
  auto gpu = create_gpu_context(gpu_options);
  REQUIRE(gpu.ok());
  {
    RayCaster caster((*gpu)->device);
    REQUIRE(caster.set_volume(*load_volume(volume)).ok());
    caster.set_transfer_function(state.transfer_function);
    const TileView whole{w.wall.wall_width, w.wall.wall_height, {0, 0, w.wall.wall_width, w.wall.wall_height}};
    auto single = caster.render(state.camera, whole, state.params);
    REQUIRE(single.ok());
    // Tiles render the wall's own rays: identical, blend zones included.
    CHECK(single->image == assembled.image());
  }
  CHECK((*gpu)->instance.validation_messages() == 0);
  CHECK_FALSE(w.validation_reported());
  WARN("frame-lock overhead on loopback, 5 nodes: median " << median(overhead) << " ms, max "
                                                           << percentile(overhead, 100));
}

TEST_CASE("A killed daemon is reported lost, the wall goes on, and it rejoins when restarted", "[wall]") {
  TestWall w(3, 64, 48, 8);
  w.start_daemons();
  auto session = w.open_session();
  protocol::State state = demo_state("sphere:24", 20, 10, w.wall);
  REQUIRE(session->set_state(state).ok());
  REQUIRE(session->wait_for_nodes(kJoin));
  for (int f = 0; f < 3; ++f) REQUIRE(session->run_frame().done.size() == 3);
  // Its records follow frame_done: let them arrive, then crash it.
  REQUIRE(session->drain_records(3, milliseconds(10'000)).empty());
  w.daemons->kill_node(1);
  // The next frame waits at most node_lost_ms (3 s) for the silent node.
  const auto start = std::chrono::steady_clock::now();
  const FrameOutcome without = session->run_frame();
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(without.lost == std::vector<std::string>{"n1"});
  CHECK(without.done.size() == 2);
  CHECK(waited < 6.0);
  CHECK(session->nodes()[1].times_lost == 1);
  CHECK(session->run_frame().done.size() == 2);  // no more waiting for it
  // Restart it: it joins with the current state and takes part again.
  state.params.sample_dist = 0.75;  // a state change while it was away
  REQUIRE(session->set_state(state).ok());
  REQUIRE(w.daemons->restart_node(1).ok());
  REQUIRE(session->wait_for_nodes(kJoin));
  CHECK(session->nodes()[1].rejoined == 1);
  const FrameOutcome back = session->run_frame();
  CHECK(back.done.size() == 3);
  REQUIRE(session->drain_records(back.frame_id, milliseconds(10'000)).empty());
  bool restarted_used_new_state = false;
  for (const auto& r : w.records) {
    if (r.node == "n1" && r.frame_id == back.frame_id) restarted_used_new_state = r.params.sample_dist == 0.75;
  }
  CHECK(restarted_used_new_state);
}

TEST_CASE("Daemons outlive their head and join the next one", "[wall]") {
  TestWall w(2, 64, 48, 8);
  w.start_daemons();
  protocol::State state = demo_state("sphere:24", 20, 10, w.wall);
  std::string first_session;
  {
    auto session = w.open_session();
    first_session = session->session_id();
    REQUIRE(session->set_state(state).ok());
    REQUIRE(session->wait_for_nodes(kJoin));
    CHECK(session->run_frame().done.size() == 2);
  }  // the head goes away without a word
  w.records.clear();
  auto session = w.open_session();  // a new head on the same ports
  CHECK(session->session_id() != first_session);
  REQUIRE(session->set_state(state).ok());
  REQUIRE(session->wait_for_nodes(kJoin));
  for (int f = 1; f <= 2; ++f) CHECK(session->run_frame().done.size() == 2);
  REQUIRE(session->drain_records(2, milliseconds(10'000)).empty());
  // The new head's frames count from 1 again, and the daemons follow.
  CHECK(record_counts(w.records).count({"n0", 1}) == 1);
  CHECK(w.daemons->running() == 2);
}

TEST_CASE("Malformed, oversized and foreign messages are rejected and counted, the session unaffected",
          "[wall]") {
  TestWall w(2, 64, 48, 8);
  w.start_daemons();
  auto session = w.open_session();
  protocol::State state = demo_state("sphere:24", 20, 10, w.wall);
  REQUIRE(session->set_state(state).ok());
  REQUIRE(session->wait_for_nodes(kJoin));

  zmq::context_t ctx;
  zmq::socket_t rogue(ctx, zmq::socket_type::dealer);
  rogue.set(zmq::sockopt::linger, 1000);
  rogue.connect(head_record_bind_endpoint(w.wall));
  // "V": this side's protocol version, "W": another one.
  const auto versioned = [](std::string text) {
    for (const auto& [mark, v] : {std::pair{"\"v\": V", protocol::kProtocolVersion},
                                  std::pair{"\"v\": W", protocol::kProtocolVersion + 1}}) {
      if (const auto at = text.find(mark); at != std::string::npos) text.replace(at, 6, "\"v\": " + std::to_string(v));
    }
    return text;
  };
  const std::vector<std::string> bad = {
      "not json at all",
      versioned(R"({"v": V, "type": "frame_done", "seq": 1, "body": {"node": "n0", "frame_id": )"),  // truncated
      versioned(R"({"v": W, "type": "hello", "seq": 1, "body": {"node": "n1"}})"),               // another version
      versioned(R"({"v": V, "type": "teleport", "seq": 1, "body": {}})"),                        // unknown type
      versioned(R"({"v": V, "type": "frame_done", "seq": 1, "body": {"node": "n0", "head_session": "s", "frame_id": -3, "state_seq": 1, "frame_ms": 1}})"),
      versioned(R"({"v": V, "type": "heartbeat", "seq": 1, "body": {"node": "n0", "head_session": ")" +
                std::string(100'000, 'x') + R"(", "state_seq": 0, "last_frame_id": 0, "rendering": 0}})"),  // oversized
      std::string(1, '\0') + std::string(40, '\xff'),
  };
  for (const auto& m : bad) rogue.send(zmq::buffer(m), zmq::send_flags::none);
  // The wall keeps rendering while the garbage arrives.
  for (int f = 0; f < 3; ++f) {
    const FrameOutcome out = session->run_frame();
    CHECK(out.done.size() == 2);
    CHECK(out.lost.empty());
  }
  session->pump(milliseconds(200));
  std::uint64_t rejected = session->unattributed_rejections().rejected();
  for (const auto& n : session->nodes()) rejected += n.rejected.rejected();
  CHECK(rejected == bad.size());  // every one counted, under its node where it named one
  std::size_t logged = 0;
  for (const auto& e : w.events) logged += e.find("rejected") != std::string::npos ? 1 : 0;
  CHECK(logged == bad.size());                         // every one logged with its origin
  CHECK(session->nodes()[0].rejected.malformed == 1);  // the readable n0 message with frame_id -3
  CHECK(session->nodes()[1].rejected.version_mismatch == 1);
  CHECK(session->drain_records(3, milliseconds(10'000)).empty());
  CHECK(session->nodes()[0].live);
  CHECK(session->nodes()[1].live);  // a forged mismatch does not cost a healthy node its place
}

TEST_CASE("With CURVE keys, only the wall's nodes reach the head and only the head reaches the nodes",
          "[wall][security]") {
  TestWall w(2, 64, 48, 8, /*curve=*/true);
  w.start_daemons();
  protocol::State state = demo_state("sphere:24", 20, 10, w.wall);
  {
    // An impostor head on the right ports but with its own key: no node joins it.
    WallConfig impostor = w.wall;
    const auto [pub, sec] = net::generate_keypair();
    REQUIRE(net::write_secret_key(w.dir + "/impostor.secret", sec).ok());
    impostor.head.curve = CurveKeys{pub, w.dir + "/impostor.secret"};
    auto fake = WallSession::open(impostor, {});
    REQUIRE(fake.ok());
    REQUIRE((*fake)->set_state(state).ok());
    CHECK_FALSE((*fake)->wait_for_nodes(milliseconds(2500)));
    CHECK((*fake)->live_nodes() == 0);
  }
  auto session = w.open_session();
  REQUIRE(session->set_state(state).ok());
  REQUIRE(session->wait_for_nodes(kJoin));

  // Strangers: one without CURVE, one with a key the wall does not know.
  zmq::context_t ctx;
  zmq::socket_t plain(ctx, zmq::socket_type::dealer), stranger(ctx, zmq::socket_type::dealer);
  const auto [pub, sec] = net::generate_keypair();
  stranger.set(zmq::sockopt::curve_serverkey, w.wall.head.curve->public_key);
  stranger.set(zmq::sockopt::curve_publickey, pub);
  stranger.set(zmq::sockopt::curve_secretkey, sec);
  for (auto* s : {&plain, &stranger}) {
    s->set(zmq::sockopt::linger, 0);
    s->connect(head_record_bind_endpoint(w.wall));
    const std::string forged = protocol::encode({1, protocol::FrameDone{"n0", session->session_id(), 99, 1, 1.0}});
    s->send(zmq::buffer(forged), zmq::send_flags::dontwait);
  }
  for (int f = 0; f < 2; ++f) CHECK(session->run_frame().done.size() == 2);
  session->pump(milliseconds(500));
  CHECK(session->refused_connections() >= 1);  // the stranger's key was refused
  // ... and said where a user looks when a node never joins.
  bool told = false;
  for (const auto& p : session->join_problems()) {
    told = told || (p.find("CURVE handshake(s) refused for a key the wall does not list, the last from") !=
                        std::string::npos &&
                    p.find(std::string(pub).substr(0, 8)) != std::string::npos);
  }
  CHECK(told);
  CHECK(session->nodes()[0].last_frame_done == 2);  // the forged frame 99 never arrived
  CHECK(session->nodes()[0].rejected.rejected() == 0);
  CHECK(session->drain_records(2, milliseconds(10'000)).empty());
}

TEST_CASE("A frame that takes longer than node_lost_ms does not cost the node its place", "[wall]") {
  // The daemon renders on a worker thread and keeps heartbeating.
  TestWall w(2, 96, 72, 8, /*curve=*/false, /*node_lost_ms=*/800);
  w.start_daemons();
  auto session = w.open_session();
  protocol::State state = demo_state("ml:48", 20, 10, w.wall);
  REQUIRE(session->set_state(state).ok());
  REQUIRE(session->wait_for_nodes(kJoin));
  CHECK(session->run_frame().done.size() == 2);
  state.params.sample_dist = 0.004;  // ~2 s a frame here, with no skipping at all
  state.params.ert = false;
  state.params.ess = false;
  state.params.ess_grid = false;
  state.params.gradients = GradientSource::Central;
  REQUIRE(session->set_state(state).ok());
  const FrameOutcome slow = session->run_frame();
  INFO("slowest node " << slow.slowest_node_ms << " ms");
  CHECK(slow.slowest_node_ms > 800.0);
  CHECK(slow.lost.empty());
  CHECK(slow.done.size() == 2);
  CHECK(session->nodes()[0].times_lost == 0);
  CHECK(session->nodes()[1].times_lost == 0);
}

TEST_CASE("CURVE secret key files: only this user's, 0600 or 0400, small, regular", "[wall][curve]") {
  const std::string dir = (std::filesystem::temp_directory_path() / ("voltune-keys-" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  const auto [pub, sec] = net::generate_keypair();
  const std::string key = dir + "/k.secret";
  REQUIRE(net::write_secret_key(key, sec).ok());
  struct stat st {};
  REQUIRE(stat(key.c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0600);  // written so from the first byte
  auto read = net::read_secret_key(key);
  REQUIRE(read.ok());
  CHECK(*read == sec);
  chmod(key.c_str(), 0400);
  CHECK(net::read_secret_key(key).ok());
  for (const mode_t mode : {0644, 0666, 0640, 0604}) {
    chmod(key.c_str(), mode);
    auto r = net::read_secret_key(key);
    INFO(std::oct << mode);
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error().message, Catch::Contains("others may read or change it") && Catch::Contains("chmod 600"));
  }
  chmod(key.c_str(), 0600);
  // /dev/zero, a FIFO, a large file: refused without reading them whole.
  for (const std::string& bad : {std::string("/dev/zero"), dir + "/fifo", dir + "/big"}) {
    if (bad.ends_with("fifo")) REQUIRE(mkfifo(bad.c_str(), 0600) == 0);
    if (bad.ends_with("big")) {
      std::ofstream(bad) << std::string(1 << 20, 'A');
      chmod(bad.c_str(), 0600);
    }
    const auto t0 = std::chrono::steady_clock::now();
    auto r = net::read_secret_key(bad);
    CHECK_FALSE(r.ok());
    CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(1));
    INFO(bad << ": " << (r ? "" : r.error().message));
  }
  std::filesystem::remove_all(dir);
}
