// A wall that always joins and heals itself (tag [wall][join]): daemons
// whose records socket connected to itself, a records path that drops
// everything for a while, loads longer than node_lost_ms, files that would
// block a loader, states no daemon takes, and daemons that end with the
// process that started them.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "common/camera.hpp"
#include "common/transfer_function.hpp"
#include "tests/support/ports.hpp"
#include "tests/support/tcp_proxy.hpp"
#include "tests/wall/wall_fixture.hpp"

using namespace voltune;
using namespace voltune::test;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

bool alive(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("State:", 0) == 0) return line.find('Z') == std::string::npos && line.find('X') == std::string::npos;
  }
  return false;
}

// Runs `fn` with environment variable `name` set, then unsets it.
template <class F>
void with_env(const char* name, const std::string& value, F fn) {
  setenv(name, value.c_str(), 1);
  fn();
  unsetenv(name);
}

}  // namespace

TEST_CASE("Daemons whose records socket connected to itself join within 5 s, in 20 of 20 rounds", "[wall][join]") {
  // Each round: fresh daemons whose first records connection is forced to
  // connect to itself (the source-port syntax, as the kernel may pick on its
  // own), started while no head listens; then a head comes.
  int joined = 0, self_connects = 0, rounds_exercised = 0;
  double slowest = 0.0;
  for (int round = 0; round < 20; ++round) {
    TestWall w(2, 32, 24, 4);
    with_env("VOLTUNE_TEST_RECORDS_SOURCE_PORT", std::to_string(w.wall.head.record_port), [&] { w.start_daemons(); });
    for (const auto& n : w.wall.nodes) REQUIRE(w.wait_for_log(n.id, "] tile ", milliseconds(30'000)));
    auto session = w.open_session();
    REQUIRE(session->set_state(demo_state("sphere:16", 20, 10, w.wall)).ok());
    const auto start = Clock::now();
    const bool all = session->wait_for_nodes(milliseconds(5'000));
    slowest = std::max(slowest, seconds_since(start));
    if (all) ++joined;
    else for (const auto& p : session->join_problems()) UNSCOPED_INFO("round " << round << ": " << p);
    int here = 0;
    for (const auto& n : w.wall.nodes) {
      if (w.log_of(n.id).find("connected to itself") != std::string::npos) ++here;
    }
    self_connects += here;
    if (here > 0) ++rounds_exercised;
    if (all) CHECK(session->run_frame().done.size() == 2);
    CHECK_FALSE(w.validation_reported());
  }
  WARN("self-connect rounds: " << joined << " of 20 joined within 5 s (slowest " << slowest << " s); "
                               << self_connects << " of 40 records sockets had connected to themselves");
  CHECK(joined == 20);
  // Both daemons ask for the same source port, so at times only one of them
  // gets it; every round must still have exercised the fault.
  CHECK(rounds_exercised == 20);
}

TEST_CASE("A records path that drops everything for 10 s heals: the node is lost, then back by itself",
          "[wall][join]") {
  TestWall w(1, 48, 32, 0, false, /*node_lost_ms=*/2000);
  const std::uint16_t proxy_port = free_ports(1)[0];
  TcpProxy proxy(proxy_port, w.wall.head.record_port);
  nlohmann::json through_proxy = w.file;
  through_proxy["head"]["record_port"] = proxy_port;
  w.start_daemons_on(w.write_wall_file("daemon-wall.json", through_proxy));
  auto session = w.open_session();
  REQUIRE(session->set_state(demo_state("sphere:16", 20, 10, w.wall)).ok());
  REQUIRE(session->wait_for_nodes(milliseconds(30'000)));
  const FrameOutcome before = session->run_frame();
  REQUIRE(before.done.size() == 1);
  // Its record follows frame_done: let it arrive before the path goes dead.
  REQUIRE(session->drain_records(before.frame_id, milliseconds(10'000)).empty());

  proxy.set_dropping(true);
  const auto dropped_at = Clock::now();
  while (seconds_since(dropped_at) < 10.0) session->pump(milliseconds(100));
  CHECK_FALSE(session->nodes()[0].live);  // silent for node_lost_ms: lost
  CHECK(session->nodes()[0].times_lost >= 1);
  proxy.set_dropping(false);
  const auto healed_at = Clock::now();
  // Its watchdog tries again at most 32 heartbeats (6.4 s) after its last try.
  REQUIRE(session->wait_for_nodes(milliseconds(15'000)));
  const double back_after = seconds_since(healed_at);
  WARN("records path dropped for 10 s: the node was back " << back_after << " s after it healed, through "
                                                           << proxy.connections() << " connections, "
                                                           << proxy.bytes_dropped() << " bytes dropped");
  CHECK(session->nodes()[0].rejoined >= 1);
  CHECK(session->nodes()[0].reconnects >= 1);  // the same daemon, on a new connection
  const std::string log = w.log_of("n0");
  CHECK_THAT(log, Catch::Contains("reconnecting on a new connection"));
  const FrameOutcome after = session->run_frame();
  CHECK(after.done.size() == 1);
  CHECK(session->drain_records(after.frame_id, milliseconds(10'000)).empty());
  CHECK(session->nodes()[0].rejected.foreign == 0);  // the same daemon is never refused as another
}

TEST_CASE("A load longer than node_lost_ms loses no node and no record, and a stop during it ends the daemon at once",
          "[wall][join]") {
  TestWall w(2, 32, 24, 4, false, /*node_lost_ms=*/2000);
  with_env("VOLTUNE_TEST_LOAD_DELAY_MS", "6000", [&] { w.start_daemons(); });
  auto session = w.open_session();
  REQUIRE(session->set_state(demo_state("sphere:16", 20, 10, w.wall)).ok());
  REQUIRE(session->wait_for_nodes(milliseconds(30'000)));
  const auto start = Clock::now();
  bool seen_loading = false;
  session->request_frame();
  std::optional<FrameOutcome> out;
  while (!(out = session->poll_frame(milliseconds(100)))) {
    for (const auto& n : session->nodes()) seen_loading = seen_loading || n.loading.has_value();
  }
  CHECK(seen_loading);  // the heartbeats said so
  CHECK(seconds_since(start) >= 5.0);
  CHECK(out->done.size() == 2);
  CHECK(out->lost.empty());
  for (int f = 0; f < 2; ++f) CHECK(session->run_frame().done.size() == 2);
  CHECK(session->drain_records(3, milliseconds(10'000)).empty());
  for (const auto& n : session->nodes()) CHECK(n.times_lost == 0);

  // Another volume: a stop signal while it loads ends the daemon within 1 s.
  protocol::State next = demo_state("ml:16", 30, 10, w.wall);
  REQUIRE(session->set_state(next).ok());
  session->pump(milliseconds(1000));  // the load has begun
  const pid_t pid = w.daemons->pids()[0];
  const auto signalled = Clock::now();
  ::kill(pid, SIGTERM);
  while (alive(pid) && seconds_since(signalled) < 5.0) {
    waitpid(pid, nullptr, WNOHANG);
    std::this_thread::sleep_for(milliseconds(20));
  }
  const double took = seconds_since(signalled);
  CHECK_FALSE(alive(pid));
  CHECK(took < 1.0);
  CHECK_THAT(w.log_of("n0"), Catch::Contains("stopped by signal while loading ml:16"));
}

TEST_CASE("A FIFO where a volume is expected is a named error within 1 s, and the daemons serve the next state",
          "[wall][join]") {
  TestWall w(2, 32, 24, 4);
  const std::string data = w.dir + "/data";
  std::filesystem::create_directories(data);
  REQUIRE(mkfifo((data + "/blocked.nrrd").c_str(), 0600) == 0);
  REQUIRE(mkfifo((data + "/blocked.raw").c_str(), 0600) == 0);
  w.set("data_dirs", nlohmann::json::array({data}));
  w.start_daemons();
  auto session = w.open_session();
  protocol::State good = demo_state("sphere:16", 20, 10, w.wall);
  REQUIRE(session->set_state(good).ok());
  REQUIRE(session->wait_for_nodes(milliseconds(30'000)));
  for (const std::string name : {"blocked.nrrd", "blocked.raw"}) {
    protocol::State fifo = good;
    fifo.volume = data + "/" + name;
    REQUIRE(session->set_state(fifo).ok());
    const auto start = Clock::now();
    const FrameOutcome out = session->run_frame();
    CHECK(seconds_since(start) < 1.0);
    REQUIRE(out.failed.size() == 2);
    for (const auto& [node, why] : out.failed) CHECK_THAT(why, Catch::Contains("is a FIFO (named pipe), not a file"));
  }
  REQUIRE(session->set_state(good).ok());
  CHECK(session->run_frame().done.size() == 2);
  CHECK_FALSE(w.validation_reported());
}

TEST_CASE("A state no daemon takes is refused by the head before it is sent", "[wall][join]") {
  TestWall w(1, 32, 24, 0);
  auto session = w.open_session();
  const protocol::State good = demo_state("sphere:16", 20, 10, w.wall);
  REQUIRE(session->set_state(good).ok());
  const std::uint64_t seq = session->state().state_seq;

  protocol::State long_name = good;
  long_name.transfer_function.name = std::string(300, 'x');
  protocol::State many_points = good;
  many_points.transfer_function.points.clear();
  for (int i = 0; i < 3000; ++i) {
    many_points.transfer_function.points.push_back({i / 2999.0, glm::dvec4(0.5, 0.5, 0.5, 0.1)});
  }
  protocol::State far = good;
  far.camera = orbit_camera(Box{}, 0, 0, 1e308);
  for (const auto& [what, state, expect] : {std::tuple{"a 300-byte TF name", long_name, "transfer_function.name"},
                                            std::tuple{"3000 TF points", many_points, "exceeds the limit"},
                                            std::tuple{"an eye at 1e308", far, "camera"}}) {
    INFO(what);
    const Status s = session->set_state(state);
    REQUIRE_FALSE(s.ok());
    CHECK_THAT(s.error().message, Catch::Contains(expect) && Catch::Contains("daemons would refuse"));
    CHECK(session->state().state_seq == seq);  // the session keeps its state
  }
}

TEST_CASE("Daemons started for a process end when it ends, however it ends", "[wall][join]") {
  TestWall w(2, 32, 24, 4);
  const std::string pids_file = w.dir + "/pids";
  const pid_t starter = fork();
  REQUIRE(starter >= 0);
  if (starter == 0) {
    // A stand-in for a test or a `--local` head that is killed.
    LocalWallOptions options;
    options.log_dir = w.dir + "/logs";
    options.extra_args = {"--reference-cache", "none"};
    auto started = LocalWall::start(w.wall_path, w.wall, options);
    if (!started) _exit(3);
    {
      std::ofstream out(pids_file);
      for (pid_t p : (*started)->pids()) out << p << "\n";
    }
    pause();
    _exit(0);
  }
  std::vector<pid_t> daemons;
  for (int i = 0; i < 300 && daemons.size() < 2; ++i) {
    std::this_thread::sleep_for(milliseconds(50));
    daemons.clear();
    std::ifstream in(pids_file);
    for (pid_t p; in >> p;) daemons.push_back(p);
  }
  REQUIRE(daemons.size() == 2);
  for (const auto& n : w.wall.nodes) REQUIRE(w.wait_for_log(n.id, "] tile ", milliseconds(30'000)));
  ::kill(starter, SIGKILL);  // no destructor, no cleanup: only --exit-with ends them
  waitpid(starter, nullptr, 0);
  const auto killed = Clock::now();
  while ((alive(daemons[0]) || alive(daemons[1])) && seconds_since(killed) < 10.0) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  CHECK_FALSE(alive(daemons[0]));
  CHECK_FALSE(alive(daemons[1]));
  CHECK(seconds_since(killed) < 2.0);
  CHECK_THAT(w.log_of("n0"), Catch::Contains("the process it serves"));
}
