#include "head/study/sweep_progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace voltune::sweep {

ProgressBar::ProgressBar(std::string label, std::uint64_t total, std::FILE* out, int tty)
    : label_(std::move(label)),
      total_(total),
      out_(out),
      tty_(tty < 0 ? isatty(fileno(out)) != 0 : tty != 0),
      start_(std::chrono::steady_clock::now()),
      last_plain_(start_) {}

ProgressBar::~ProgressBar() {
  if (!finished_ && drawn_ && tty_) std::fputc('\n', out_);
}

std::string ProgressBar::format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "?";
  const auto s = static_cast<long long>(std::llround(seconds));
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", s / 3600, (s / 60) % 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lld:%02lld", s / 60, s % 60);
  }
  return buf;
}

std::string ProgressBar::line(std::uint64_t done, double elapsed_s, const std::string& status) const {
  constexpr int kWidth = 24;
  const double fraction = total_ == 0 ? 1.0 : std::min(1.0, static_cast<double>(done) / static_cast<double>(total_));
  const int filled = static_cast<int>(std::floor(fraction * kWidth));
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '-');
  std::string eta = "?";
  if (done >= total_) {
    eta = format_duration(0.0);
  } else if (done > 0) {
    eta = format_duration(elapsed_s / static_cast<double>(done) * static_cast<double>(total_ - done));
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s [%s] %3.0f%% %llu/%llu  ETA %s  elapsed %s", label_.c_str(), bar.c_str(),
                100.0 * fraction, static_cast<unsigned long long>(done), static_cast<unsigned long long>(total_),
                eta.c_str(), format_duration(elapsed_s).c_str());
  std::string out = buf;
  if (!status.empty()) out += "  " + status;
  return out;
}

void ProgressBar::draw(const std::string& text, bool final_line) {
  if (tty_) {
    // Clear the rest of the old line; keep it within a terminal's width.
    std::string t = text.size() > 150 ? text.substr(0, 150) : text;
    std::fprintf(out_, "\r%s\033[K%s", t.c_str(), final_line ? "\n" : "");
  } else {
    std::fprintf(out_, "%s\n", text.c_str());
  }
  std::fflush(out_);
  drawn_ = true;
}

void ProgressBar::update(std::uint64_t done, const std::string& status) {
  done_ = done;
  status_ = status;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (!tty_) {
    if (now - last_plain_ < std::chrono::seconds(5) && done < total_ && drawn_) return;
    last_plain_ = now;
  }
  draw(line(done, elapsed, status), false);
}

void ProgressBar::message(const std::string& text) {
  if (tty_ && drawn_) std::fprintf(out_, "\r\033[K");
  std::fprintf(out_, "%s\n", text.c_str());
  if (tty_ && drawn_) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    draw(line(done_, elapsed, status_), false);
  }
  std::fflush(out_);
}

void ProgressBar::finish(const std::string& status) {
  if (finished_) return;
  finished_ = true;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  draw(line(done_, elapsed, status), true);
}

}  // namespace voltune::sweep
