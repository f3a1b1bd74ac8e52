#pragma once
// Leveled logging to stderr, one line per message, shared by every process.
#include <sstream>
#include <string>
#include <string_view>

namespace aben::log {

enum class Level { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3, kOff = 4 };

void set_level(Level level);
Level level();
// Parses "debug", "info", "warn", "error", "off"; throws std::invalid_argument otherwise.
Level parse_level(std::string_view name);
// Prefix every line with a component name, e.g. "encoder#1".
void set_tag(std::string tag);

void write(Level level, std::string_view message);

// A value from outside (a request id, a peer's text) as a log line may show it: unchanged up to
// `max` bytes, else its first `max` bytes, "..." and its length, so a 10 MB id stays one short line.
std::string clip(std::string_view value, std::size_t max = 200);

template <typename... Args>
void emit(Level lvl, const Args&... args) {
  if (lvl < level()) return;
  std::ostringstream out;
  (out << ... << args);
  write(lvl, out.str());
}
template <typename... Args>
void debug(const Args&... a) {
  emit(Level::kDebug, a...);
}
template <typename... Args>
void info(const Args&... a) {
  emit(Level::kInfo, a...);
}
template <typename... Args>
void warn(const Args&... a) {
  emit(Level::kWarn, a...);
}
template <typename... Args>
void error(const Args&... a) {
  emit(Level::kError, a...);
}

}  // namespace aben::log
