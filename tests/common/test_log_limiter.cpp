// Peer-triggered log lines (common/log_limiter.hpp): counted, not repeated.
#include <catch2/catch.hpp>

#include "common/log_limiter.hpp"

using namespace voltune;
using std::chrono::milliseconds;

TEST_CASE("A flood of one kind is written in full 10 times, then once a period with the count held back",
          "[common.log]") {
  LogLimiter limiter(10, milliseconds(10'000), 4);
  const LogLimiter::Clock::time_point t0{};
  int written = 0;
  for (int i = 0; i < 20'000; ++i) {
    if (limiter.admit("rejected", "bad message", t0 + milliseconds(i / 10))) ++written;  // 20 000 in 2 s
  }
  CHECK(written == 10);
  CHECK(limiter.count("rejected") == 20'000);
  const auto next = limiter.admit("rejected", "bad message", t0 + milliseconds(10'001));
  REQUIRE(next);
  CHECK_THAT(*next, Catch::Contains("(+19990 like it since the last line; 20001 in all)"));
  // Another kind has its own ten; invented kinds beyond the cap share one slot.
  CHECK(limiter.admit("resend", "frame 3 asked again", t0));
  for (int k = 0; k < 100; ++k) (void)limiter.admit("kind " + std::to_string(k), "x", t0);
  CHECK(limiter.count("*") >= 97);
}
