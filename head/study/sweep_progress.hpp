#pragma once
// A progress bar with an ETA on stderr: one line redrawn in place on a
// terminal, plain lines (at most one every few seconds, and the last) when
// stderr is a file or a pipe.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace voltune::sweep {

class ProgressBar {
 public:
  // `total` units (frames); `tty`: -1 decides from isatty(fileno(out)).
  ProgressBar(std::string label, std::uint64_t total, std::FILE* out = stderr, int tty = -1);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void set_total(std::uint64_t total) { total_ = total; }
  // `done` units so far (absolute); `status` says what is being done.
  void update(std::uint64_t done, const std::string& status);
  // Prints a line above the bar (a log message) without breaking it.
  void message(const std::string& text);
  void finish(const std::string& status = "done");

  // The line as drawn (for tests): "label [#####-----]  50% 5/10  ETA 0:12  status".
  std::string line(std::uint64_t done, double elapsed_s, const std::string& status) const;
  static std::string format_duration(double seconds);  // "1:05", "1:02:03"

 private:
  void draw(const std::string& text, bool final_line);

  std::string label_;
  std::uint64_t total_ = 0;
  std::uint64_t done_ = 0;
  std::FILE* out_;
  bool tty_ = false;
  bool finished_ = false;
  bool drawn_ = false;
  std::string status_;
  std::chrono::steady_clock::time_point start_, last_plain_;
};

}  // namespace voltune::sweep
