#pragma once
// Whether a daemon's records reach the head, judged from what comes back:
// the head answers every hello with a welcome (events) and every hello and
// heartbeat with an ack (records socket). A daemon that hears a head's
// events while nothing it sends is answered has a records path that leads
// nowhere (a connection to itself, a stale peer, a firewall dropping one
// way); it replaces its records socket, waiting longer after each try that
// brought no answer. Pure logic on a clock the caller passes in.
#include <chrono>
#include <optional>
#include <string>

namespace voltune {

class JoinWatch {
 public:
  using Clock = std::chrono::steady_clock;
  using ms = std::chrono::milliseconds;

  JoinWatch(ms heartbeat, Clock::time_point now);

  // Any event of a head; `session` is the head session it names ("" when
  // it names none): a new session is a new head, which gets the whole patience.
  void heard_head(Clock::time_point now, const std::string& session = {});
  void answered(Clock::time_point now);     // a welcome for this node, or an ack holding its name
  void reconnected(Clock::time_point now);  // the records socket was replaced

  // Why the records socket should be replaced now ("" when it should not):
  // a head is there (events within presence_window()), and it went on
  // speaking for patience() after the last answer, reconnect or its arrival
  // (whichever is latest) without answering. A head that ends right after an
  // answer is gone, not deaf: its silence proves nothing.
  std::string verdict(Clock::time_point now, bool welcomed) const;

  ms patience() const;  // grows 2x per unanswered reconnect, up to kMaxPatienceBeats heartbeats
  ms presence_window() const;
  int reconnects_unanswered() const { return unanswered_; }

  static constexpr int kPatienceBeats = 4;
  static constexpr int kMaxPatienceBeats = 64;
  static constexpr ms kMinPatience{2000};

 private:
  ms heartbeat_;
  std::optional<Clock::time_point> last_event_;
  std::string last_session_;
  Clock::time_point present_since_, last_answer_, last_reconnect_;
  int unanswered_ = 0;
};

}  // namespace voltune
