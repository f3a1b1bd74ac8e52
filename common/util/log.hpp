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
