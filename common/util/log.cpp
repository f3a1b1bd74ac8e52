#include "aben/util/log.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <stdexcept>

#include "aben/util/enum_names.hpp"

namespace aben::log {
namespace {
std::atomic<Level> g_level{Level::kInfo};
std::mutex g_mutex;
std::string g_tag;
const char* name_of(Level l) {
  static constexpr const char* kNames[] = {"debug", "info", "warn", "error", "off"};
  static_assert(std::size(kNames) == static_cast<std::size_t>(Level::kOff) + 1);
  return util::enum_name(l, kNames, "off");
}
}  // namespace

std::string clip(std::string_view value, std::size_t max) {
  if (value.size() <= max) return std::string(value);
  std::string out(value.substr(0, max));
  out.append("... (").append(std::to_string(value.size())).append(" bytes)");
  return out;
}

void set_level(Level l) { g_level = l; }
Level level() { return g_level; }

Level parse_level(std::string_view name) {
  for (Level l : {Level::kDebug, Level::kInfo, Level::kWarn, Level::kError, Level::kOff})
    if (name == name_of(l)) return l;
  throw std::invalid_argument("unknown log level '" + std::string(name) +
                              "' (expected debug, info, warn, error or off)");
}

void set_tag(std::string tag) {
  std::lock_guard lock(g_mutex);
  g_tag = std::move(tag);
}

void write(Level l, std::string_view message) {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%H:%M:%S", &tm);
  std::lock_guard lock(g_mutex);
  std::fprintf(stderr, "%s.%03lld %-5s %s%s%.*s\n", stamp, static_cast<long long>(ms), name_of(l),
               g_tag.c_str(), g_tag.empty() ? "" : ": ", static_cast<int>(message.size()), message.data());
}

}  // namespace aben::log
