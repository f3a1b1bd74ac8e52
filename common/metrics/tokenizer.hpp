#pragma once
// Tokenisation applied before every captioning metric: `ascii-lower-alnum-hyphen-v1`.
//   - ASCII A-Z is lowercased;
//   - a token is a maximal run of [a-z0-9];
//   - a '-' is kept (inside the token) only when both neighbours are [a-z0-9];
//   - every other character (spaces, punctuation, non-ASCII bytes) separates tokens and is dropped.
// "Kindly  grab, the x-ray--film!" -> {"kindly", "grab", "the", "x-ray", "film"}.
#include <string>
#include <string_view>
#include <vector>

namespace aben::metrics {

inline constexpr std::string_view kTokenizerName = "ascii-lower-alnum-hyphen-v1";

std::vector<std::string> tokenize(std::string_view text);
// The tokens joined by one space (the form coco-caption scorers receive).
std::string normalize(std::string_view text);

}  // namespace aben::metrics
