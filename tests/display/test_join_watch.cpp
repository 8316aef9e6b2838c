// The daemon's judgement of its own join (display/join_watch.hpp), its token
// file, and the self-connection check, without a head or a GPU.
#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/protocol.hpp"
#include "display/connection_monitor.hpp"
#include "display/daemon_token.hpp"
#include "display/join_watch.hpp"

using namespace voltune;
using std::chrono::milliseconds;

namespace {
using Clock = JoinWatch::Clock;
const Clock::time_point t0{};
Clock::time_point at(long ms) { return t0 + milliseconds(ms); }
}  // namespace

TEST_CASE("Without a head nothing is judged, and a head that never answers is judged after the patience",
          "[display.join]") {
  JoinWatch w(milliseconds(500), at(0));
  CHECK(w.patience() == milliseconds(2000));
  CHECK(w.verdict(at(60'000), false).empty());  // no head heard: nothing to judge by
  // A head appears at 60 s: it gets the whole patience from then on.
  for (long t = 60'000; t <= 61'900; t += 500) w.heard_head(at(t));
  CHECK(w.verdict(at(61'900), false).empty());
  w.heard_head(at(62'000));
  const std::string v = w.verdict(at(62'000), false);
  CHECK_THAT(v, Catch::Contains("has not answered our hello for 2000 ms"));
  // A welcomed daemon whose heartbeats go unanswered says so in other words.
  CHECK_THAT(w.verdict(at(62'000), true), Catch::Contains("acknowledged nothing we sent"));
}

TEST_CASE("Answers keep the verdict away, and a head that goes quiet is not judged", "[display.join]") {
  JoinWatch w(milliseconds(200), at(0));
  for (long t = 0; t <= 20'000; t += 200) {
    w.heard_head(at(t));
    if (t % 400 == 0) w.answered(at(t));  // an ack every other heartbeat
    CHECK(w.verdict(at(t), true).empty());
  }
  // The head stops publishing (it is busy, or gone): silence proves nothing,
  // also within the presence window (a head that ended after its last ack).
  CHECK(w.verdict(at(20'000 + 2'500), true).empty());
  CHECK(w.verdict(at(20'000 + 3'500), true).empty());
  CHECK(w.verdict(at(60'000), true).empty());
}

TEST_CASE("A head session that follows another within the presence window gets the whole patience",
          "[display.join]") {
  JoinWatch w(milliseconds(250), at(0));
  for (long t = 0; t <= 5'000; t += 250) {
    w.heard_head(at(t), "A");
    w.answered(at(t));
  }
  // A ends at 5 s; B's first event comes 2.5 s later (a loaded machine).
  for (long t = 7'500; t < 7'500 + 2'000; t += 250) {
    w.heard_head(at(t), "B");
    CHECK(w.verdict(at(t), false).empty());
  }
  w.heard_head(at(9'500), "B");
  CHECK_THAT(w.verdict(at(9'500), false), Catch::Contains("has not answered our hello for 2000 ms"));
}

TEST_CASE("Each unanswered reconnect doubles the patience, up to 64 heartbeats, and an answer resets it",
          "[display.join]") {
  JoinWatch w(milliseconds(500), at(0));
  const std::vector<long> expected = {2000, 4000, 8000, 16000, 32000, 32000, 32000};
  long t = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    CHECK(w.patience() == milliseconds(expected[i]));
    // Events keep coming; the verdict falls exactly one patience after the reconnect.
    long until = t + expected[i];
    for (; t < until; t += 250) {
      w.heard_head(at(t));
      CHECK(w.verdict(at(t), false).empty());
    }
    w.heard_head(at(t));
    CHECK_FALSE(w.verdict(at(t), false).empty());
    w.reconnected(at(t));
  }
  w.answered(at(t));
  CHECK(w.patience() == milliseconds(2000));
  CHECK(w.reconnects_unanswered() == 0);
}

TEST_CASE("A TCP socket connected to itself is recognised, an ordinary connection is not", "[display.join]") {
  // Bind a socket to a free port, then connect it to that very port: Linux
  // completes the connection to itself (a simultaneous open).
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  REQUIRE(fd >= 0);
  const int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0);
  socklen_t len = sizeof(a);
  REQUIRE(getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0);
  REQUIRE(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0);
  const auto self = self_connection(fd);
  REQUIRE(self.has_value());
  CHECK(*self == "127.0.0.1:" + std::to_string(ntohs(a.sin_port)));
  close(fd);

  // A listener and a client on another port: two ends, not one.
  const int server = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in s{};
  s.sin_family = AF_INET;
  s.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(bind(server, reinterpret_cast<sockaddr*>(&s), sizeof(s)) == 0);
  len = sizeof(s);
  getsockname(server, reinterpret_cast<sockaddr*>(&s), &len);
  REQUIRE(listen(server, 1) == 0);
  const int client = socket(AF_INET, SOCK_STREAM, 0);
  REQUIRE(connect(client, reinterpret_cast<sockaddr*>(&s), sizeof(s)) == 0);
  CHECK_FALSE(self_connection(client).has_value());
  CHECK_FALSE(self_connection(server).has_value());  // not connected at all
  close(client);
  close(server);
}

TEST_CASE("A daemon's token file is made 0600 once, read back, and refused when others may read it",
          "[display.join]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("voltune_token_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = (dir / "left.token").string();
  auto first = load_or_create_token(path);
  REQUIRE(first.ok());
  CHECK(protocol::is_token(*first));
  struct stat st {};
  REQUIRE(stat(path.c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0600);
  auto again = load_or_create_token(path);
  REQUIRE(again.ok());
  CHECK(*again == *first);  // a restarted daemon keeps it

  chmod(path.c_str(), 0644);
  auto open_to_all = load_or_create_token(path);
  REQUIRE_FALSE(open_to_all.ok());
  CHECK_THAT(open_to_all.error().message, Catch::Contains("others may read or write it (mode 644)") &&
                                              Catch::Contains(path));
  chmod(path.c_str(), 0600);
  std::ofstream(path) << "not a token\n";
  CHECK_THAT(load_or_create_token(path).error().message, Catch::Contains("does not hold a token"));

  const std::string link = (dir / "link.token").string();
  fs::create_symlink(path, link);
  CHECK_THAT(load_or_create_token(link).error().message, Catch::Contains("symbolic link"));
  const std::string fifo = (dir / "fifo.token").string();
  REQUIRE(mkfifo(fifo.c_str(), 0600) == 0);
  CHECK_THAT(load_or_create_token(fifo).error().message, Catch::Contains("not a regular file"));
  fs::remove_all(dir);
}
