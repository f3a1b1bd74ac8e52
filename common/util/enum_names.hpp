#pragma once
// Names of dense enums (enumerators 0, 1, ... in order), read from a table beside the enum's
// functions: one line per name instead of a switch, and a static_assert there checks the count.
#include <cstddef>

namespace aben::util {

// names[e], or `fallback` for a value outside the table.
template <typename E, std::size_t N>
constexpr const char* enum_name(E e, const char* const (&names)[N], const char* fallback = "?") {
  const auto i = static_cast<std::size_t>(e);
  return i < N ? names[i] : fallback;
}

}  // namespace aben::util
