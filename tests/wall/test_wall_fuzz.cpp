// Fuzz-style tests of the head's and the daemons' message handling: bounded,
// deterministic seeds, every message type, extreme numbers, forged
// identities and sessions. Neither side may crash; the head writes no record
// it did not ask for; the real nodes' records arrive intact; and the daemons
// serve the next real head as if nothing had happened.
#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <map>
#include <random>
#include <set>

#include <nlohmann/json.hpp>

#include "common/transfer_function.hpp"
#include "tests/wall/fake_peers.hpp"
#include "tests/wall/wall_fixture.hpp"

using namespace voltune;
using namespace voltune::test;
using nlohmann::json;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

namespace {

constexpr milliseconds kJoin{60'000};

// Picks one of `options` with the generator.
template <class T>
const T& pick(std::mt19937_64& rng, const std::vector<T>& options) {
  return options[std::uniform_int_distribution<std::size_t>(0, options.size() - 1)(rng)];
}

// Numbers a sender could put anywhere: zero, negatives, the ends of every
// integer type, doubles at their limits, and strings where numbers belong.
json extreme_number(std::mt19937_64& rng) {
  static const std::vector<json> values = {
      0, 1, -1, 7, 255, 4096, 65536, 4294967295ULL, 4294967296ULL, std::uint64_t{1} << 34, std::uint64_t{1} << 53,
      9223372036854775807LL, 18446744073709551615ULL, -9223372036854775807LL - 1, 0.5, -0.0, 1e9, 1e9 + 1, 1e308,
      -1e308, 5e-324, "inf", "-inf", "nan", nullptr, true, "7", json::array(), json::object()};
  return pick(rng, values);
}

// Replaces a few leaves of `j` with extreme values (recursively).
void mutate_leaves(json& j, std::mt19937_64& rng, double p) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (j.is_object()) {
    for (auto& [key, v] : j.items()) {
      if (!v.is_structured() && u(rng) < p) v = extreme_number(rng);
      else mutate_leaves(v, rng, p);
    }
  } else if (j.is_array()) {
    for (auto& v : j) {
      if (!v.is_structured() && u(rng) < p) v = extreme_number(rng);
      else mutate_leaves(v, rng, p);
    }
  }
}

// Byte-level damage to an encoded message.
void damage(std::string& s, std::mt19937_64& rng) {
  if (s.empty()) return;
  const std::size_t pos = std::uniform_int_distribution<std::size_t>(0, s.size() - 1)(rng);
  switch (std::uniform_int_distribution<int>(0, 3)(rng)) {
    case 0: s.resize(pos); break;
    case 1: s[pos] = static_cast<char>(rng()); break;
    case 2: s.insert(pos, std::string(1 + rng() % 8, static_cast<char>(rng()))); break;
    default: s.erase(pos, 1 + rng() % 16);
  }
}

struct RecordsSideContext {
  std::string session;
  std::uint64_t frame = 1, state_seq = 1;
  protocol::State state;
  TileView view;
  // Sent from this node's own connection: in its name, only what cannot be
  // true (a hello or an answer to the pending frame would be the truth).
  std::string own_node;
};

// One records-socket message of any type, as a forger would craft it.
std::string forged_record_message(std::mt19937_64& rng, const RecordsSideContext& c) {
  const std::vector<std::string> nodes = {"n0", "n1", "n2", "ghost", "", "all", "x';touch${IFS}PWNED;'",
                                          std::string(200, 'n')};
  const std::vector<std::string> sessions = {c.session, c.session, "", "another-head", std::string(300, 's')};
  const std::vector<std::uint64_t> frames = {0, 1, c.frame, c.frame + 1, c.frame - 1, std::uint64_t{1} << 34,
                                             ~std::uint64_t{0}};
  const std::string node = pick(rng, nodes), session = pick(rng, sessions);
  std::uint64_t frame = pick(rng, frames);
  unsigned type = static_cast<unsigned>(rng() % 7);
  if (node == c.own_node) {
    if (frame == c.frame) frame += 1000;
    if (type == 0) type = 1;
  }
  protocol::AnyMessage body;
  switch (type) {
    case 0: body = protocol::Hello{node, 4242, "forged device", protocol::kProtocolVersion, {"counters"}, protocol::new_token()}; break;
    case 1: body = protocol::Heartbeat{node, session, c.state_seq, frame}; break;
    case 2: body = protocol::FrameDone{node, session, frame, c.state_seq, 1.0}; break;
    case 3: body = protocol::FrameFailed{node, session, frame, c.state_seq, "forged"}; break;
    case 4: {
      MetricRecord r;
      r.node = node;
      r.frame_id = frame;
      r.volume = c.state.volume;
      r.transfer_function = c.state.transfer_function.name;
      r.camera = c.state.camera;
      r.params = c.state.params;
      r.view = c.view;
      r.device = "forged device";
      r.rays = ~std::uint64_t{0};
      body = protocol::Record{node, session, frame, r};
      break;
    }
    case 5: {
      protocol::TileImage t{node, session, frame, protocol::ImageKind::Full, c.view.tile.width, c.view.tile.height,
                            protocol::ImageEncoding::Rgba8Base64,
                            std::vector<std::uint8_t>(std::size_t{c.view.tile.width} * c.view.tile.height * 4, 9)};
      body = t;
      break;
    }
    default: body = protocol::ErrorReport{node, "forged error"};
  }
  json j = protocol::to_json(protocol::Message{rng() % 1000, body});
  if (rng() % 3 == 0) mutate_leaves(j["body"], rng, 0.3);
  if (rng() % 10 == 0) j["v"] = pick(rng, std::vector<json>{1, 3, -1, 2.0, "2"});
  std::string bytes = j.dump(-1, ' ', false, json::error_handler_t::replace);
  if (rng() % 8 == 0) damage(bytes, rng);
  return bytes;
}

}  // namespace

TEST_CASE("Fuzz: forged and extreme messages of every type never crash the head nor reach its records",
          "[wall][fuzz]") {
  // n0 and n1 are real daemons; n2 is played by the test on its own
  // connection, answering every frame truthfully between its lies.
  TestWall w(3, 48, 32, 8);
  w.start_daemons();
  w.daemons->kill_node(2);
  auto session = w.open_session();
  protocol::State state = demo_state("sphere:16", 20, 10, w.wall);
  REQUIRE(session->set_state(state).ok());
  FakeNode n2(w.wall, "n2");
  const auto sid = n2.join(*session, "n2", kJoin);
  REQUIRE(sid);
  REQUIRE(session->wait_for_nodes(kJoin));
  FakeNode forger(w.wall);
  const TileView view2 = tile_view(w.wall, 2);

  constexpr int kFrames = 8, kPerFrame = 250;
  std::mt19937_64 rng(20261216);
  std::uint64_t sent = 0;
  for (int f = 0; f < kFrames; ++f) {
    state.camera = orbit_camera(Box{}, 20.0 + 7 * f, 10.0, 1.0);
    REQUIRE(session->set_state(state).ok());
    const std::uint64_t id = session->request_frame();
    RecordsSideContext stranger{*sid, id, session->state().state_seq, session->state(), view2, ""};
    RecordsSideContext own = stranger;
    own.own_node = "n2";
    for (int i = 0; i < kPerFrame; ++i, ++sent) {
      // Most from a stranger's connection, some from n2's own.
      if (rng() % 4 == 0) n2.send_raw(forged_record_message(rng, own));
      else forger.send_raw(forged_record_message(rng, stranger));
    }
    const auto& c = stranger;
    // n2 answers truthfully, with its heartbeat.
    n2.send(protocol::Heartbeat{"n2", *sid, c.state_seq, id - 1});
    n2.send(protocol::FrameDone{"n2", *sid, id, c.state_seq, 2.0});
    MetricRecord r;
    r.node = "n2";
    r.frame_id = id;
    r.volume = state.volume;
    r.transfer_function = state.transfer_function.name;
    r.camera = session->state().camera;
    r.params = state.params;
    r.view = view2;
    r.device = "n2 truthful";
    n2.send(protocol::Record{"n2", *sid, id, r});
    std::optional<FrameOutcome> out;
    for (int k = 0; k < 600 && !out; ++k) out = session->poll_frame(milliseconds(100));
    REQUIRE(out);
    INFO("frame " << id);
    CHECK(out->done.size() == 3);
    CHECK(out->failed.empty());
    CHECK(out->lost.empty());
  }
  CHECK(session->drain_records(kFrames, milliseconds(10'000)).empty());
  session->pump(milliseconds(300));

  // Exactly one record per node and frame: the daemons' and n2's true ones.
  std::map<std::pair<std::string, std::uint64_t>, int> counts;
  for (const auto& r : w.records) {
    ++counts[{r.node, r.frame_id}];
    CHECK(r.device != "forged device");
    CHECK(r.volume == state.volume);
    CHECK(r.frame_id >= 1);
    CHECK(r.frame_id <= static_cast<std::uint64_t>(kFrames));
  }
  CHECK(counts.size() == 3u * kFrames);
  for (const auto& [key, n] : counts) CHECK(n == 1);
  for (const auto& n : session->nodes()) {
    CHECK(n.live);
    if (n.id != "n2") CHECK(n.device != "forged device");
  }
  std::uint64_t rejected = session->unattributed_rejections().rejected();
  for (const auto& n : session->nodes()) rejected += n.rejected.rejected();
  WARN("fuzz: " << sent << " forged messages, " << rejected << " rejected and counted, " << w.events.size()
                << " log lines");
  CHECK(rejected > sent / 2);       // most are refused outright (some hellos/errors of n2's own pass)
  CHECK(w.events.size() < sent);    // the log is bounded, the counts are not
  CHECK_FALSE(w.validation_reported());
}

TEST_CASE("Fuzz: a head impostor's garbage and extremes never crash a daemon, which then serves the real head",
          "[wall][fuzz]") {
  TestWall w(2, 48, 32, 8);
  std::filesystem::create_directories(w.dir + "/data");
  w.set("data_dirs", {"data"});
  w.start_daemons();
  const std::string sid = "fuzz-head";
  {
    FakeHead fake(w.wall);
    std::set<std::string> joined;
    const auto t0 = Clock::now();
    while (joined.size() < 2 && Clock::now() - t0 < kJoin) {
      for (const char* id : {"n0", "n1"}) fake.publish(id, protocol::Welcome{id, sid});
      for (const auto& hb : of_type<protocol::Heartbeat>(fake.receive(milliseconds(200)))) {
        if (hb.head_session == sid) joined.insert(hb.node);
      }
    }
    REQUIRE(joined.size() == 2);

    std::mt19937_64 rng(424242);
    const std::vector<std::string> volumes = {
        "ml:16", "sphere:12", "jet:4096x4096x4096", "ml:100000", "sphere:0", "/etc/shadow", "../../etc/passwd",
        w.dir + "/data/../wall.json", w.dir + "/data/missing.nrrd", std::string(4096, 'v'), "jet:", "ml:-1"};
    const std::vector<std::string> sessions = {sid, sid, sid, "another-head", ""};
    const std::vector<std::string> topics = {"all", "all", "n0", "n1", "n", "n0-extra", ""};
    protocol::State base = demo_state("ml:16", 20, 10, w.wall);
    constexpr int kEvents = 1200;
    for (int i = 0; i < kEvents; ++i) {
      protocol::AnyMessage body;
      const std::uint64_t seq = pick(rng, std::vector<std::uint64_t>{1, 2, 3, 1000, ~std::uint64_t{0}});
      switch (rng() % 6) {
        case 0: {
          protocol::State s = base;
          s.head_session = pick(rng, sessions);
          s.state_seq = seq;
          s.volume = pick(rng, volumes);
          body = s;
          break;
        }
        case 1:
          body = protocol::Frame{pick(rng, sessions), pick(rng, std::vector<std::uint64_t>{1, 2, 50, ~std::uint64_t{0}}),
                                 seq, protocol::ImageRequest::None, 64};
          break;
        case 2: {
          // quit only in a session the daemons did not join: it must be ignored.
          const bool own = rng() % 2 == 0;
          body = protocol::Command{own ? sid : "another-head",
                                   own ? protocol::CommandKind::CaptureReference : protocol::CommandKind::Quit};
          break;
        }
        case 3: body = protocol::Welcome{pick(rng, std::vector<std::string>{"n0x", "ghost", "n1-"}), "stray"}; break;
        case 4: body = protocol::ErrorReport{"n0", "you are wrong"}; break;
        default: body = protocol::Frame{sid, 3, 1, protocol::ImageRequest::Preview, 8192};
      }
      json j = protocol::to_json(protocol::Message{static_cast<std::uint64_t>(i), body});
      if (rng() % 3 == 0) mutate_leaves(j["body"], rng, 0.25);
      std::string bytes = j.dump(-1, ' ', false, json::error_handler_t::replace);
      if (rng() % 8 == 0) damage(bytes, rng);
      fake.publish_raw(pick(rng, topics), bytes);
      if (i % 100 == 0) (void)fake.receive(milliseconds(50));  // let the daemons' replies drain
    }
    (void)fake.receive(milliseconds(1000));
    CHECK(w.daemons->running() == 2);
  }
  // The real head: its own scene, every record, both daemons alive.
  CHECK(w.daemons->running() == 2);
  auto session = w.open_session();
  protocol::State real = demo_state("sphere:24", 40, 15, w.wall);
  real.params.sample_dist = 0.5;
  REQUIRE(session->set_state(real).ok());
  REQUIRE(session->wait_for_nodes(kJoin));
  for (int f = 0; f < 2; ++f) {
    const FrameOutcome out = session->run_frame();
    CHECK(out.done.size() == 2);
    CHECK(out.failed.empty());
  }
  REQUIRE(session->drain_records(2, milliseconds(10'000)).empty());
  REQUIRE(w.records.size() == 4);
  for (const auto& r : w.records) {
    CHECK(r.volume == real.volume);
    CHECK(r.params.sample_dist == 0.5);
  }
  CHECK_FALSE(w.validation_reported());
}
