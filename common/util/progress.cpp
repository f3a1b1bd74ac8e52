#include "aben/util/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace aben {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const auto s = static_cast<long long>(seconds + 0.5);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%02lld:%02lld", s / 60, s % 60);
  return buf;
}

ProgressBar::ProgressBar(std::string label, std::int64_t total, std::FILE* out)
    : label_(std::move(label)),
      total_(std::max<std::int64_t>(total, 0)),
      out_(out),
      tty_(isatty(fileno(out)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {
  draw(true);
}

ProgressBar::~ProgressBar() { finish(); }

double ProgressBar::elapsed_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressBar::advance(std::int64_t n, const std::string& status) {
  done_ = std::min(done_ + n, total_ > 0 ? total_ : done_ + n);
  if (!status.empty()) status_ = status;
  draw(false);
}

void ProgressBar::set_status(const std::string& status) {
  status_ = status;
  draw(false);
}

void ProgressBar::finish() {
  if (finished_) return;
  draw(true);
  if (tty_) std::fputc('\n', out_);
  std::fflush(out_);
  finished_ = true;
}

void ProgressBar::draw(bool force) {
  const auto now = std::chrono::steady_clock::now();
  const double fraction = total_ > 0 ? static_cast<double>(done_) / static_cast<double>(total_) : 1.0;
  if (tty_) {
    if (!force && now - last_draw_ < std::chrono::milliseconds(100) && done_ != total_) return;
  } else {
    // A plain line only when a new quarter is reached (or a forced draw shows new work).
    const int quarter = static_cast<int>(fraction * 4.0);
    if (quarter == last_quarter_ && (!force || done_ == last_drawn_done_)) return;
    last_quarter_ = quarter;
    last_drawn_done_ = done_;
  }
  last_draw_ = now;
  const double elapsed = elapsed_seconds();
  const double rate = elapsed > 0 ? static_cast<double>(done_) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done_) / rate : NAN;
  constexpr int kWidth = 28;
  const int filled = static_cast<int>(fraction * kWidth);
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(out_, "%s%s [%s] %3d%% %lld/%lld  %.1f/s  %s<%s  %s%s", tty_ ? "\r" : "", label_.c_str(),
               bar.c_str(), static_cast<int>(fraction * 100.0), static_cast<long long>(done_),
               static_cast<long long>(total_), rate, format_duration(elapsed).c_str(),
               format_duration(eta).c_str(), status_.c_str(), tty_ ? "\033[K" : "\n");
  std::fflush(out_);
}

}  // namespace aben
