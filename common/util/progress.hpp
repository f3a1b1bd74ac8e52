#pragma once
// A progress bar for long work (data generation, training, evaluation).
// On a terminal it redraws one line in place; otherwise (CI, pipes) it prints a plain
// line at 0%, 25%, 50%, 75% and 100%, so logs stay short.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace aben {

class ProgressBar {
 public:
  ProgressBar(std::string label, std::int64_t total, std::FILE* out = stderr);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // Advances by `n` units; `status` (e.g. "loss 2.31") is shown after the bar.
  void advance(std::int64_t n = 1, const std::string& status = {});
  void set_status(const std::string& status);
  // Draws the final state and ends the line. Called by the destructor if not before.
  void finish();

  std::int64_t done() const { return done_; }
  double elapsed_seconds() const;

 private:
  void draw(bool force);

  std::string label_;
  std::int64_t total_;
  std::int64_t done_ = 0;
  std::string status_;
  std::FILE* out_;
  bool tty_;
  bool finished_ = false;
  int last_quarter_ = -1;
  std::int64_t last_drawn_done_ = -1;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

// "1:02:03" / "02:03" for an ETA or elapsed time.
std::string format_duration(double seconds);

}  // namespace aben
