#include "display/join_watch.hpp"

#include <algorithm>

namespace voltune {

JoinWatch::JoinWatch(ms heartbeat, Clock::time_point now)
    : heartbeat_(heartbeat), present_since_(now), last_answer_(now), last_reconnect_(now) {}

JoinWatch::ms JoinWatch::presence_window() const { return std::max(4 * heartbeat_, ms(3000)); }

JoinWatch::ms JoinWatch::patience() const {
  const ms base = std::max(kPatienceBeats * heartbeat_, kMinPatience);
  const ms most = std::max(kMaxPatienceBeats * heartbeat_, base);
  ms p = base;
  for (int i = 0; i < unanswered_ && p < most; ++i) p *= 2;
  return std::min(p, most);
}

void JoinWatch::heard_head(Clock::time_point now, const std::string& session) {
  // A head that was away (or never there), or another head, arrives now: it
  // gets the whole patience before its silence counts.
  const bool other_head = !session.empty() && session != last_session_;
  if (!last_event_ || now - *last_event_ > presence_window() || other_head) present_since_ = now;
  if (!session.empty()) last_session_ = session;
  last_event_ = now;
}

void JoinWatch::answered(Clock::time_point now) {
  last_answer_ = now;
  unanswered_ = 0;
}

void JoinWatch::reconnected(Clock::time_point now) {
  last_reconnect_ = now;
  ++unanswered_;
}

std::string JoinWatch::verdict(Clock::time_point now, bool welcomed) const {
  if (!last_event_ || now - *last_event_ > presence_window()) return {};  // no head to judge by
  const auto since = std::max({last_answer_, last_reconnect_, present_since_});
  if (*last_event_ - since < patience()) return {};  // it has not spoken long enough since
  const auto waited = std::chrono::duration_cast<ms>(now - since);
  const std::string for_ms = std::to_string(waited.count()) + " ms";
  return welcomed ? "the head's events arrive but it has acknowledged nothing we sent for " + for_ms
                  : "the head's events arrive but it has not answered our hello for " + for_ms;
}

}  // namespace voltune
