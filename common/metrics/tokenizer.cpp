#include "aben/metrics/tokenizer.hpp"

#include <algorithm>

namespace aben::metrics {
namespace {

char lower_ascii(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }
bool is_alnum_lower(char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'); }

}  // namespace

std::vector<std::string> tokenize(std::string_view text) {
  std::vector<std::string> tokens;
  // Words are separated by spaces (mostly): one allocation instead of a doubling series.
  tokens.reserve(static_cast<std::size_t>(std::count(text.begin(), text.end(), ' ')) + 1);
  std::string current;
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n; ++i) {
    const char c = lower_ascii(text[i]);
    if (is_alnum_lower(c)) {
      current.push_back(c);
      continue;
    }
    if (c == '-' && i > 0 && i + 1 < n && is_alnum_lower(lower_ascii(text[i - 1])) &&
        is_alnum_lower(lower_ascii(text[i + 1]))) {
      current.push_back('-');
      continue;
    }
    if (!current.empty()) tokens.push_back(std::move(current));
    current.clear();
  }
  if (!current.empty()) tokens.push_back(std::move(current));
  return tokens;
}

std::string normalize(std::string_view text) {
  std::string out;
  for (const auto& t : tokenize(text)) {
    if (!out.empty()) out.push_back(' ');
    out += t;
  }
  return out;
}

}  // namespace aben::metrics
