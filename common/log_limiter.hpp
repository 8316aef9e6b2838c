#pragma once
// Keeps a log readable when a peer can trigger its lines: the first few of
// each kind are written in full, then at most one a period, carrying how many
// were held back since the last one written. Every event is still counted.
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace voltune {

class LogLimiter {
 public:
  using Clock = std::chrono::steady_clock;
  explicit LogLimiter(std::uint64_t in_full = 10, std::chrono::milliseconds period = std::chrono::seconds(10),
                      std::size_t max_kinds = 256)
      : in_full_(in_full), period_(period), max_kinds_(max_kinds) {}

  // The line to write for one more event of `kind` (text as given, or with
  // " (+N like it since)" appended), or nothing while it is held back.
  std::optional<std::string> admit(const std::string& kind, const std::string& text, Clock::time_point now = Clock::now()) {
    auto it = kinds_.find(kind);
    if (it == kinds_.end()) {
      // Kinds are few by design; a peer inventing new ones shares one slot.
      it = kinds_.size() < max_kinds_ ? kinds_.emplace(kind, Kind{}).first : kinds_.emplace("*", Kind{}).first;
    }
    Kind& k = it->second;
    ++k.count;
    if (k.count <= in_full_) {
      k.last_written = now;
      return text;
    }
    if (now - k.last_written < period_) {
      ++k.held;
      return std::nullopt;
    }
    std::string line = text;
    if (k.held > 0) line += " (+" + std::to_string(k.held) + " like it since the last line; " + std::to_string(k.count) + " in all)";
    k.held = 0;
    k.last_written = now;
    return line;
  }
  std::uint64_t count(const std::string& kind) const {
    const auto it = kinds_.find(kind);
    return it == kinds_.end() ? 0 : it->second.count;
  }

 private:
  struct Kind {
    std::uint64_t count = 0, held = 0;
    Clock::time_point last_written{};
  };
  std::uint64_t in_full_;
  std::chrono::milliseconds period_;
  std::size_t max_kinds_;
  std::map<std::string, Kind> kinds_;
};

}  // namespace voltune
