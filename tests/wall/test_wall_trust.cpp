// A wall that can be trusted across sessions and against messages that lie
// (issue 12): each head session renders its own scene, a node that cannot
// render fails the frame at once, a node that never answers leaves the lock,
// and what a second connection says in a node's name, or what a node says
// about frames it was not asked, is refused and counted.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <zmq.hpp>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "common/camera.hpp"
#include "common/transfer_function.hpp"
#include "common/volume_io.hpp"
#include "display/gpu_context.hpp"
#include "display/raycaster.hpp"
#include "head/wall/image.hpp"
#include "tests/wall/fake_peers.hpp"
#include "tests/wall/wall_fixture.hpp"

using namespace voltune;
using namespace voltune::test;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

namespace {

constexpr milliseconds kJoin{60'000};

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The whole wall rendered in one piece with `state`: what the tiles must assemble to.
ImageRGBA8 single_render(const WallConfig& wall, const protocol::State& state) {
  GpuOptions gpu_options;
  gpu_options.validation = true;
  auto gpu = create_gpu_context(gpu_options);
  REQUIRE(gpu.ok());
  ImageRGBA8 image;
  {
    RayCaster caster((*gpu)->device);
    REQUIRE(caster.set_volume(*load_volume(state.volume)).ok());
    caster.set_transfer_function(state.transfer_function);
    const TileView whole{wall.wall_width, wall.wall_height, {0, 0, wall.wall_width, wall.wall_height}};
    auto single = caster.render(state.camera, whole, state.params);
    REQUIRE(single.ok());
    image = single->image;
  }
  CHECK((*gpu)->instance.validation_messages() == 0);
  return image;
}

// Runs `frames` frames of `state` (the last one with full tiles) and waits
// for their records.
void run_scene(WallSession& session, const protocol::State& state, int frames) {
  REQUIRE(session.set_state(state).ok());
  REQUIRE(session.wait_for_nodes(kJoin));
  for (int f = 1; f <= frames; ++f) {
    const FrameOutcome out = session.run_frame(f == frames ? protocol::ImageRequest::Full : protocol::ImageRequest::None);
    CHECK(out.failed.empty());
    CHECK(out.lost.empty());
  }
  CHECK(session.drain_records(session.next_frame_id() - 1, milliseconds(10'000)).empty());
  session.pump(milliseconds(300));
}

// A record a daemon would send for `frame_id` of `state` on tile `view`.
MetricRecord record_for(const std::string& node, std::uint64_t frame_id, const protocol::State& state,
                        const TileView& view) {
  MetricRecord r;
  r.node = node;
  r.frame_id = frame_id;
  r.volume = state.volume;
  r.transfer_function = state.transfer_function.name;
  r.camera = state.camera;
  r.params = state.params;
  r.view = view;
  r.frame_ms = 5.0;
  return r;
}

protocol::State scene_a(const WallConfig& wall) {
  protocol::State a = demo_state("ml:32", 20, 10, wall);
  a.transfer_function = *preset_transfer_function("grey");
  a.params.sample_dist = 1.0;
  return a;
}

protocol::State scene_b(const WallConfig& wall) {
  protocol::State b = demo_state("sphere:24", 40, 15, wall);
  b.params.sample_dist = 0.5;
  return b;
}

void check_records_are(const std::vector<MetricRecord>& records, const protocol::State& scene, std::size_t count) {
  CHECK(records.size() == count);
  for (const auto& r : records) {
    INFO(r.node << " frame " << r.frame_id);
    CHECK(r.volume == scene.volume);
    CHECK(r.transfer_function == scene.transfer_function.name);
    CHECK(r.params.sample_dist == scene.params.sample_dist);
  }
}

}  // namespace

TEST_CASE("Two head sessions in a row on the same daemons each render their own scene", "[wall][trust]") {
  TestWall w(2, 64, 48, 8);
  w.start_daemons();
  const protocol::State a = scene_a(w.wall), b = scene_b(w.wall);
  {
    auto first = w.open_session();
    run_scene(*first, a, 2);
    check_records_are(w.records, a, 4);
  }
  w.records.clear();
  w.images.clear();
  auto second = w.open_session();  // a new head: its state_seq counts from 1 again
  run_scene(*second, b, 2);
  check_records_are(w.records, b, 4);
  // Pixels: the assembled wall is B rendered in one piece.
  WallImage assembled(w.wall.wall_width, w.wall.wall_height);
  for (const auto& image : w.images) {
    if (image.frame_id == 2) REQUIRE(assembled.add(w.wall, image).ok());
  }
  REQUIRE(assembled.complete());
  CHECK(assembled.image() == single_render(w.wall, b));
  CHECK_FALSE(w.validation_reported());
}

TEST_CASE("A head killed in the middle of a frame: the next head starts clean", "[wall][trust]") {
  TestWall w(2, 64, 48, 8);
  w.start_daemons();
  const protocol::State a = scene_a(w.wall), b = scene_b(w.wall);
  {
    auto killed = w.open_session();
    REQUIRE(killed->set_state(a).ok());
    REQUIRE(killed->wait_for_nodes(kJoin));
    killed->request_frame();  // and gone before the answer, as with SIGKILL
  }
  w.records.clear();
  auto next = w.open_session();
  run_scene(*next, b, 3);
  check_records_are(w.records, b, 6);
  // The daemons' answers to the dead head's frame reach the new head on the
  // same connection: refused as another session's, never taken as its own.
  for (const auto& n : next->nodes()) {
    INFO(n.id << ": " << n.rejected.last_error);
    CHECK(n.rejected.foreign == 0);
  }
}

TEST_CASE("A node that cannot render fails the frame at once, naming why, and tells nothing of other files",
          "[wall][trust]") {
  TestWall w(2, 64, 48, 8);
  namespace fs = std::filesystem;
  fs::create_directories(w.dir + "/data");
  const auto write_cube = [](const std::string& path) {
    std::ofstream(path, std::ios::binary) << std::string(8 * 8 * 8, '\x80');
    std::ofstream(path + ".json") << R"({"dims": [8, 8, 8], "type": "uint8"})";
  };
  write_cube(w.dir + "/outside.raw");
  write_cube(w.dir + "/data/cube.raw");
  w.set("data_dirs", {"data"});
  w.start_daemons();
  auto session = w.open_session();
  protocol::State state = demo_state("sphere:24", 20, 10, w.wall);
  REQUIRE(session->set_state(state).ok());
  REQUIRE(session->wait_for_nodes(kJoin));
  REQUIRE(session->run_frame().done.size() == 2);

  const auto failures_for = [&](const std::string& volume) {
    state.volume = volume;
    REQUIRE(session->set_state(state).ok());
    const auto t0 = Clock::now();
    const FrameOutcome out = session->run_frame();
    CHECK(seconds_since(t0) < 10.0);  // no waiting for a timeout
    CHECK(out.done.empty());
    CHECK(out.lost.empty());
    REQUIRE(out.failed.size() == 2);
    return out.failed;
  };
  const auto outside = failures_for(w.dir + "/outside.raw");
  for (const auto& [node, why] : outside) {
    CHECK_THAT(why, Catch::Contains("is outside the data folders") && Catch::Contains("outside.raw"));
  }
  // A file that does not exist gets the same answer, but for its name.
  const auto missing = failures_for(w.dir + "/no-such-file.raw");
  std::string expected = outside[0].second;
  expected.replace(expected.find("outside.raw"), 11, "no-such-file.raw");
  CHECK(missing[0].second == expected);
  CHECK(session->nodes()[0].frames_failed == 2);
  CHECK_THAT(session->nodes()[0].last_error, Catch::Contains("outside the data folders"));

  // Inside the data folder it loads; a procedural volume always does.
  state.volume = w.dir + "/data/cube.raw";
  REQUIRE(session->set_state(state).ok());
  CHECK(session->run_frame().done.size() == 2);
  state.volume = "sphere:24";
  REQUIRE(session->set_state(state).ok());
  CHECK(session->run_frame().done.size() == 2);
  CHECK(session->drain_records(session->next_frame_id() - 1, milliseconds(10'000)).empty());
}

TEST_CASE("A node that heartbeats but never answers fails the frame after frame_ms and leaves the lock",
          "[wall][trust]") {
  TestWall w(1, 64, 48, 0);
  w.set("timeouts.frame_ms", 1500);
  auto session = w.open_session();
  REQUIRE(session->set_state(demo_state("sphere:24", 20, 10, w.wall)).ok());
  auto node = std::make_unique<FakeNode>(w.wall, "n0");
  const auto joined = node->join(*session, "n0");
  REQUIRE(joined);
  REQUIRE(session->wait_for_nodes(milliseconds(5000)));
  std::atomic<bool> stop{false};
  std::thread beats([&, id = *joined] {
    while (!stop) {
      node->send(protocol::Heartbeat{"n0", id, 0, 0});  // alive, but never a frame
      std::this_thread::sleep_for(milliseconds(100));
    }
  });
  const auto t0 = Clock::now();
  const FrameOutcome out = session->run_frame();
  const double waited = seconds_since(t0);
  stop = true;
  beats.join();
  REQUIRE(out.failed.size() == 1);
  CHECK(out.failed[0].first == "n0");
  CHECK_THAT(out.failed[0].second, Catch::Contains("no answer within timeouts.frame_ms (1500 ms)"));
  CHECK(waited >= 1.4);
  CHECK(waited < 5.0);
  CHECK_FALSE(session->nodes()[0].live);  // out of the lock until it answers again
  CHECK(session->nodes()[0].times_lost == 1);
}

TEST_CASE("What a second connection says in a live node's name is refused, and records and names stay true",
          "[wall][trust]") {
  TestWall w(2, 64, 48, 8);
  w.start_daemons();
  auto session = w.open_session();
  const protocol::State state = demo_state("sphere:24", 20, 10, w.wall);
  REQUIRE(session->set_state(state).ok());
  REQUIRE(session->wait_for_nodes(kJoin));
  for (int f = 0; f < 2; ++f) REQUIRE(session->run_frame().done.size() == 2);
  const std::string device = session->nodes()[0].device;
  REQUIRE_FALSE(device.empty());

  FakeNode forger(w.wall);
  const std::string sid = session->session_id();
  const std::uint64_t next = session->next_frame_id();
  const TileView view0 = tile_view(w.wall, 0);
  std::vector<protocol::AnyMessage> forged = {
      protocol::Hello{"n0", 1, "forged device", protocol::kProtocolVersion, {}, protocol::new_token()},
      protocol::Heartbeat{"n1", sid, session->state().state_seq, 1},
      protocol::FrameDone{"n0", sid, next, session->state().state_seq, 1e9},
      protocol::FrameFailed{"n1", sid, next, session->state().state_seq, "forged failure"},
      protocol::Record{"n0", sid, 1, record_for("n0", 1, state, view0)},  // a frame that exists, a second record
      protocol::Record{"n0", sid, next, record_for("n0", next, state, view0)},
      protocol::Record{"n0", sid, ~std::uint64_t{0}, record_for("n0", ~std::uint64_t{0}, state, view0)},
      protocol::ErrorReport{"n1", "forged error"},
  };
  for (const auto& m : forged) forger.send(m);
  session->pump(milliseconds(300));
  for (int f = 0; f < 2; ++f) {
    const FrameOutcome out = session->run_frame();
    CHECK(out.done.size() == 2);
    CHECK(out.failed.empty());
  }
  REQUIRE(session->drain_records(session->next_frame_id() - 1, milliseconds(10'000)).empty());
  std::map<std::pair<std::string, std::uint64_t>, int> counts;
  for (const auto& r : w.records) {
    ++counts[{r.node, r.frame_id}];
    CHECK(r.device == device);  // from the daemons, every one
  }
  CHECK(counts.size() == 8);  // 2 nodes x frames 1..4
  for (const auto& [key, n] : counts) CHECK(n == 1);
  CHECK(session->nodes()[0].device == device);  // the forged hello renamed nothing
  CHECK(session->nodes()[1].last_error.find("forged") == std::string::npos);
  const std::uint64_t foreign = session->nodes()[0].rejected.foreign + session->nodes()[1].rejected.foreign;
  CHECK(foreign == forged.size());
}

TEST_CASE("Forged heartbeats do not keep a stopped node in the lock", "[wall][trust]") {
  TestWall w(2, 64, 48, 8, /*curve=*/false, /*node_lost_ms=*/1500);
  w.start_daemons();
  auto session = w.open_session();
  REQUIRE(session->set_state(demo_state("sphere:24", 20, 10, w.wall)).ok());
  REQUIRE(session->wait_for_nodes(kJoin));
  REQUIRE(session->run_frame().done.size() == 2);
  REQUIRE(session->drain_records(1, milliseconds(10'000)).empty());
  w.daemons->kill_node(1);
  std::atomic<bool> stop{false};
  std::thread beats([&, sid = session->session_id(), seq = session->state().state_seq] {
    FakeNode forger(w.wall);
    while (!stop) {
      forger.send(protocol::Heartbeat{"n1", sid, seq, 1});
      std::this_thread::sleep_for(milliseconds(50));
    }
  });
  const auto t0 = Clock::now();
  const FrameOutcome out = session->run_frame();
  const double waited = seconds_since(t0);
  const FrameOutcome after = session->run_frame();
  stop = true;
  beats.join();
  CHECK(out.lost == std::vector<std::string>{"n1"});
  CHECK(waited < 5.0);
  CHECK(after.done == std::vector<std::string>{"n0"});
  CHECK_FALSE(session->nodes()[1].live);
  CHECK(session->nodes()[1].rejected.foreign > 10);
}

TEST_CASE("A node's own connection cannot report frames it was not asked, twice, or for another scene",
          "[wall][trust]") {
  TestWall w(1, 64, 48, 0);
  auto session = w.open_session();
  const protocol::State state = demo_state("sphere:24", 20, 10, w.wall);
  REQUIRE(session->set_state(state).ok());
  FakeNode node(w.wall, "n0");
  const auto joined = node.join(*session, "n0");
  REQUIRE(joined);
  const std::string sid = *joined;
  REQUIRE(session->wait_for_nodes(milliseconds(5000)));
  const std::uint64_t id = session->request_frame(protocol::ImageRequest::Full);
  const std::uint64_t seq = session->state().state_seq;
  const TileView view = tile_view(w.wall, 0);
  const auto huge = ~std::uint64_t{0};
  MetricRecord other_scene = record_for("n0", id, state, view);
  other_scene.volume = "ml:64";
  MetricRecord other_params = record_for("n0", id, state, view);
  other_params.params.sample_dist = 2.0;
  MetricRecord other_tile = record_for("n0", id, state, view);
  other_tile.view.tile.x = 1;
  std::vector<protocol::AnyMessage> lies = {
      protocol::Record{"n0", sid, id, record_for("n0", id, state, view)},  // before its frame_done
      protocol::FrameDone{"n0", sid, huge, seq, 1.0},                       // never asked (2^64 - 1)
      protocol::FrameDone{"n0", sid, std::uint64_t{1} << 34, seq, 1.0},
      protocol::FrameDone{"n0", "another-session", id, seq, 1.0},
      protocol::FrameDone{"n0", sid, id, seq + 1, 1.0},                     // another state
      protocol::Heartbeat{"n0", sid, seq, huge},                            // claims frames never asked
      protocol::Heartbeat{"n0", sid, seq + 5, 0},                           // a state never sent
  };
  for (const auto& m : lies) node.send(m);
  session->pump(milliseconds(300));
  CHECK(session->frame_pending());
  // The truth, then more lies about the same frame.
  node.send(protocol::FrameDone{"n0", sid, id, seq, 2.0});
  const std::vector<protocol::AnyMessage> after = {
      protocol::FrameDone{"n0", sid, id, seq, 2.0},  // a second answer
      protocol::Record{"n0", sid, id, other_scene},
      protocol::Record{"n0", sid, id, other_params},
      protocol::Record{"n0", sid, id, other_tile},
      protocol::Record{"n0", sid, id, record_for("n0", id, state, view)},  // the true one
      protocol::Record{"n0", sid, id, record_for("n0", id, state, view)},  // and again
      protocol::Record{"n0", sid, huge, record_for("n0", huge, state, view)},
      protocol::TileImage{"n0", sid, id, protocol::ImageKind::Full, 63, 48, protocol::ImageEncoding::Rgba8Base64,
                          std::vector<std::uint8_t>(63 * 48 * 4, 1)},
      protocol::TileImage{"n0", sid, id, protocol::ImageKind::Full, 64, 48, protocol::ImageEncoding::Rgba8Base64,
                          std::vector<std::uint8_t>(64 * 48 * 4, 1)},  // the true one
      protocol::TileImage{"n0", sid, id, protocol::ImageKind::Full, 64, 48, protocol::ImageEncoding::Rgba8Base64,
                          std::vector<std::uint8_t>(64 * 48 * 4, 2)},
  };
  for (const auto& m : after) node.send(m);
  std::optional<FrameOutcome> out;
  for (int i = 0; i < 50 && !out; ++i) out = session->poll_frame(milliseconds(100));
  REQUIRE(out);
  CHECK(out->done == std::vector<std::string>{"n0"});
  session->pump(milliseconds(300));
  REQUIRE(w.records.size() == 1);
  CHECK(w.records[0].frame_id == id);
  REQUIRE(w.images.size() == 1);
  CHECK(w.images[0].data[0] == 1);
  const protocol::NodeStatus& status = session->nodes()[0].rejected;
  INFO(status.last_error);
  CHECK(status.foreign == 0);
  // All but the true record and tile; the record naming a tile outside the
  // wall does not even parse.
  CHECK(status.malformed == 1);
  CHECK(status.unasked + status.malformed == lies.size() + after.size() - 2);
  CHECK(session->nodes()[0].last_frame_done == id);
  CHECK(session->nodes()[0].live);
}

TEST_CASE("A program holding the head's ports leaves nothing behind and learns nothing of the files",
          "[wall][trust]") {
  TestWall w(2, 64, 48, 8);
  namespace fs = std::filesystem;
  fs::create_directories(w.dir + "/data");
  // A crafted MetaImage inside the data folder: huge sizes, a header size past the end.
  std::ofstream(w.dir + "/data/crafted.mhd") << "ObjectType = Image\nNDims = 3\nDimSize = 2147483647 715827883 3\n"
                                                 "ElementType = MET_FLOAT\nHeaderSize = -1\nElementDataFile = crafted.raw\n";
  std::ofstream(w.dir + "/data/crafted.raw") << "x";
  w.set("data_dirs", {"data"});
  w.start_daemons();
  const protocol::State real = scene_b(w.wall);
  {
    FakeHead fake(w.wall);
    const std::string sid = "fake-session";
    // Welcome both until their heartbeats name the fake session.
    std::set<std::string> joined;
    const auto t0 = Clock::now();
    while (joined.size() < 2 && seconds_since(t0) < 60) {
      for (const char* id : {"n0", "n1"}) fake.publish(id, protocol::Welcome{id, sid});
      for (const auto& hb : of_type<protocol::Heartbeat>(fake.receive(milliseconds(200)))) {
        if (hb.head_session == sid) joined.insert(hb.node);
      }
    }
    REQUIRE(joined.size() == 2);
    const auto errors_for = [&](const std::string& volume, std::uint64_t seq) {
      protocol::State s = scene_a(w.wall);
      s.head_session = sid;
      s.state_seq = seq;
      s.volume = volume;
      fake.publish("all", s);
      fake.publish("all", protocol::Frame{sid, seq, seq, protocol::ImageRequest::None, 64});
      std::vector<protocol::FrameFailed> failed;
      const auto start = Clock::now();
      while (failed.size() < 2 && seconds_since(start) < 30) {
        for (auto& f : of_type<protocol::FrameFailed>(fake.receive(milliseconds(200)))) failed.push_back(f);
      }
      REQUIRE(failed.size() == 2);
      return failed[0].message;
    };
    const std::string passwd = errors_for("/etc/passwd", 1);
    const std::string none = errors_for("/etc/no-such-file-here", 2);
    CHECK_THAT(passwd, Catch::Contains("outside the data folders"));
    std::string expected = passwd;
    expected.replace(expected.find("/etc/passwd"), 11, "/etc/no-such-file-here");
    CHECK(none == expected);
    const std::string crafted = errors_for(w.dir + "/data/crafted.mhd", 3);
    CHECK_THAT(crafted, Catch::Contains("crafted.mhd"));
    CHECK(w.daemons->running() == 2);
    // A scene it may load: rendered for the fake head, which then goes away.
    protocol::State s = scene_a(w.wall);
    s.head_session = sid;
    s.state_seq = 4;
    fake.publish("all", s);
    fake.publish("all", protocol::Frame{sid, 4, 4, protocol::ImageRequest::None, 64});
    std::size_t done = 0;
    const auto start = Clock::now();
    while (done < 2 && seconds_since(start) < 30) done += of_type<protocol::FrameDone>(fake.receive(milliseconds(200))).size();
    CHECK(done == 2);
  }
  auto session = w.open_session();
  run_scene(*session, real, 2);
  check_records_are(w.records, real, 4);
  CHECK(w.daemons->running() == 2);
}

TEST_CASE("A record refused after its frame_done is not waited for: drain_records returns at once", "[wall][trust]") {
  TestWall w(1, 64, 48, 0);
  auto session = w.open_session();
  const protocol::State state = demo_state("sphere:24", 20, 10, w.wall);
  REQUIRE(session->set_state(state).ok());
  FakeNode node(w.wall, "n0");
  const auto joined = node.join(*session, "n0");
  REQUIRE(joined);
  REQUIRE(session->wait_for_nodes(milliseconds(5000)));
  const std::uint64_t id = session->request_frame();
  node.send(protocol::FrameDone{"n0", *joined, id, session->state().state_seq, 1.0});
  std::optional<FrameOutcome> out;
  for (int i = 0; i < 100 && !out; ++i) out = session->poll_frame(milliseconds(50));
  REQUIRE(out);
  REQUIRE(out->done.size() == 1);
  // Its record comes in another scene's name: refused, so it never arrives.
  MetricRecord wrong = record_for("n0", id, state, tile_view(w.wall, 0));
  wrong.volume = "ml:64";
  node.send(protocol::Record{"n0", *joined, id, wrong});
  session->pump(milliseconds(300));
  REQUIRE(session->nodes()[0].rejected.rejected() >= 1);
  const auto t0 = Clock::now();
  const auto missing = session->drain_records(id, milliseconds(10'000));
  const double waited = seconds_since(t0);
  REQUIRE(missing.size() == 1);
  CHECK(missing[0] == std::pair<std::string, std::uint64_t>{"n0", id});
  CHECK(waited < 0.5);  // not the 10 s timeout

  // Without a refusal the record is waited for (and arrives late).
  const std::uint64_t next = session->request_frame();
  node.send(protocol::FrameDone{"n0", *joined, next, session->state().state_seq, 1.0});
  out.reset();
  for (int i = 0; i < 100 && !out; ++i) out = session->poll_frame(milliseconds(50));
  REQUIRE(out);
  std::thread late([&] {
    std::this_thread::sleep_for(milliseconds(700));
    node.send(protocol::Record{"n0", *joined, next, record_for("n0", next, state, tile_view(w.wall, 0))});
  });
  const auto t1 = Clock::now();
  const auto still = session->drain_records(next, milliseconds(10'000));
  late.join();
  CHECK(seconds_since(t1) >= 0.6);
  CHECK(still.size() == 1);  // only the refused one of the first frame
}

TEST_CASE("A lost node's name stays its own: an impostor's hello is refused, the real daemon is back after SIGCONT",
          "[wall][trust]") {
  TestWall w(2, 64, 48, 8, /*curve=*/false, /*node_lost_ms=*/1500);
  w.start_daemons();
  auto session = w.open_session();
  const protocol::State state = demo_state("sphere:24", 20, 10, w.wall);
  REQUIRE(session->set_state(state).ok());
  REQUIRE(session->wait_for_nodes(kJoin));
  REQUIRE(session->run_frame().done.size() == 2);
  const std::string device = session->nodes()[1].device;
  const pid_t pid = w.daemons->pids()[1];
  ::kill(pid, SIGSTOP);  // silent past node_lost_ms: lost
  const auto stopped = Clock::now();
  while (session->nodes()[1].live && seconds_since(stopped) < 10) session->pump(milliseconds(100));
  REQUIRE_FALSE(session->nodes()[1].live);

  // Any program now claims the name: hellos, heartbeats, answers to every frame.
  FakeNode impostor(w.wall, "n1");
  std::uint64_t forged = 0;
  for (int f = 0; f < 6; ++f) {
    impostor.send(protocol::Hello{"n1", 666, "IMPOSTOR", protocol::kProtocolVersion, {"counters"}, protocol::new_token()});
    const std::uint64_t id = session->request_frame();
    impostor.send(protocol::Heartbeat{"n1", session->session_id(), session->state().state_seq, 0});
    impostor.send(protocol::FrameDone{"n1", session->session_id(), id, session->state().state_seq, 1.0});
    MetricRecord r = record_for("n1", id, state, tile_view(w.wall, 1));
    r.device = "IMPOSTOR";
    impostor.send(protocol::Record{"n1", session->session_id(), id, r});
    ++forged;
    std::optional<FrameOutcome> out;
    while (!(out = session->poll_frame(milliseconds(100)))) {}
    CHECK(out->done == std::vector<std::string>{"n0"});
  }
  CHECK_FALSE(session->nodes()[1].live);
  CHECK(session->nodes()[1].device == device);  // not renamed
  CHECK(session->nodes()[1].rejected.foreign >= forged);

  // The real daemon wakes: back within 2 heartbeats (plus the time to notice).
  ::kill(pid, SIGCONT);
  const auto woke = Clock::now();
  REQUIRE(session->wait_for_nodes(milliseconds(10'000)));
  const double back = seconds_since(woke);
  WARN("the real daemon was back " << back << " s after SIGCONT (heartbeat " << w.wall.timeouts.heartbeat_ms << " ms)");
  CHECK(back <= 2.0 * w.wall.timeouts.heartbeat_ms / 1000.0 + 0.5);
  const FrameOutcome after = session->run_frame();
  CHECK(after.done.size() == 2);
  CHECK(session->drain_records(after.frame_id, milliseconds(10'000)).empty());
  CHECK(session->nodes()[1].device == device);
}

namespace {
long rss_kib() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}
}  // namespace

TEST_CASE("50 subscribers that never read do not grow the head's memory over 3000 frames", "[wall][trust]") {
  TestWall w(2, 16, 12, 2);
  w.start_daemons();
  // Sinks that keep nothing (the fixture's keep every record, which would be
  // the growth measured here).
  std::uint64_t records = 0;
  SessionSinks sinks;
  sinks.record = [&records](const MetricRecord&) { ++records; };
  auto opened = WallSession::open(w.wall, sinks);
  REQUIRE(opened.ok());
  auto session = std::move(opened).value();
  REQUIRE(session->set_state(demo_state("sphere:8", 20, 10, w.wall)).ok());
  REQUIRE(session->wait_for_nodes(kJoin));
  // The stalled subscribers live in a child process, so that their own
  // buffers are not counted as the head's.
  int ready[2];
  REQUIRE(pipe(ready) == 0);
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    zmq::context_t ctx;
    std::vector<zmq::socket_t> subs;
    for (int i = 0; i < 50; ++i) {
      subs.emplace_back(ctx, zmq::socket_type::sub);
      // As little buffered on this side as can be: what is not taken waits in the head.
      subs.back().set(zmq::sockopt::rcvhwm, 1);
      subs.back().set(zmq::sockopt::rcvbuf, 4096);
      subs.back().set(zmq::sockopt::subscribe, "");
      subs.back().connect("tcp://127.0.0.1:" + std::to_string(w.wall.head.event_port));
    }
    const char c = 'r';
    (void)!write(ready[1], &c, 1);
    pause();  // never reads
    _exit(0);
  }
  char c = 0;
  REQUIRE(read(ready[0], &c, 1) == 1);
  session->pump(milliseconds(500));  // every subscription is live
  long at_1000 = 0;
  protocol::State flying = session->state();
  for (int f = 1; f <= 3000; ++f) {
    flying.camera = orbit_camera(Box{}, 0.1 * f, 10, 3.0);  // a new state every frame, as when flying
    REQUIRE(session->set_state(flying).ok());
    REQUIRE(session->run_frame().done.size() == 2);
    if (f == 1000) at_1000 = rss_kib();
  }
  const long at_3000 = rss_kib();
  ::kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  WARN("head RSS with 50 stalled subscribers: " << at_1000 << " KiB at frame 1000, " << at_3000 << " KiB at frame 3000");
  CHECK(static_cast<double>(at_3000) <= 1.05 * static_cast<double>(at_1000));
  CHECK(session->drain_records(3000, milliseconds(10'000)).empty());
  CHECK(records == 6000);
}
