#pragma once
// Rate limiting of repeated log lines: a peer that sends a flood of bad messages must not turn
// the log into a flood too (nor spend the loop's time formatting it). At most one line per
// reason class per period is let through; the ones held back are counted, and the count is
// given with the next line of that class ("... and N more like it") or by drain() once the
// period is over. Thread-safe (one mutex); header-only.
//
//   util::RateLimiter limiter;                       // one line per class per second
//   if (const auto d = limiter.admit("unannounced"); d.emit)
//     log::warn(reason, util::RateLimiter::more_like_it(d.suppressed));
//   for (const auto& [cls, n] : limiter.drain())     // now and then, e.g. each loop turn
//     log::warn(cls, ": ", n, " more like it");
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace aben::util {

class RateLimiter {
 public:
  using Clock = std::chrono::steady_clock;

  struct Decision {
    bool emit = false;             // write this line
    std::uint64_t suppressed = 0;  // when emit: lines of this class held back since its last line
  };

  // Classes are chosen by the caller (never a peer's string); past `max_classes` distinct
  // ones, the rest share the class "other" so the table stays bounded.
  explicit RateLimiter(Clock::duration period = std::chrono::seconds(1), std::size_t max_classes = 64)
      : period_(period), max_classes_(max_classes) {}

  Decision admit(std::string_view reason_class, Clock::time_point now = Clock::now()) {
    std::lock_guard lock(mutex_);
    Entry& e = entry(reason_class);
    if (e.emitted_once && now - e.last_emit < period_) {
      ++e.suppressed;
      ++total_suppressed_;
      return {false, 0};
    }
    Decision d{true, e.suppressed};
    e.suppressed = 0;
    e.last_emit = now;
    e.emitted_once = true;
    return d;
  }

  // The classes whose period has passed with lines held back, with their counts; those counts
  // are reset (the next line of the class is let through at once and reports none).
  std::vector<std::pair<std::string, std::uint64_t>> drain(Clock::time_point now = Clock::now()) {
    std::lock_guard lock(mutex_);
    std::vector<std::pair<std::string, std::uint64_t>> out;
    for (auto& [name, e] : entries_)
      if (e.suppressed > 0 && now - e.last_emit >= period_) {
        out.emplace_back(name, e.suppressed);
        e.suppressed = 0;
        e.emitted_once = false;
      }
    return out;
  }

  // Lines held back over the limiter's life.
  std::uint64_t total_suppressed() const {
    std::lock_guard lock(mutex_);
    return total_suppressed_;
  }

  // " (and N more like it)" when n > 0, else "": the suffix of an admitted line.
  static std::string more_like_it(std::uint64_t n) {
    if (n == 0) return {};
    std::string s = " (... and ";
    s += std::to_string(n);
    s += " more like it)";
    return s;
  }

 private:
  struct Entry {
    Clock::time_point last_emit{};
    bool emitted_once = false;
    std::uint64_t suppressed = 0;
  };
  Entry& entry(std::string_view reason_class) {
    auto it = entries_.find(reason_class);
    if (it != entries_.end()) return it->second;
    const std::string_view name = entries_.size() < max_classes_ ? reason_class : std::string_view("other");
    return entries_.try_emplace(std::string(name)).first->second;
  }

  Clock::duration period_;
  std::size_t max_classes_;
  mutable std::mutex mutex_;
  std::map<std::string, Entry, std::less<>> entries_;
  std::uint64_t total_suppressed_ = 0;
};

}  // namespace aben::util
