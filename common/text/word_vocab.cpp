#include "aben/text/word_vocab.hpp"

#include <algorithm>
#include <stdexcept>

#include "aben/text/special_tokens.hpp"
#include "aben/text/wordpiece_trainer.hpp"

namespace aben::text {

Vocabulary build_word_vocab(const std::vector<std::string>& sentences, const WordVocabOptions& options) {
  if (options.min_count < 1)
    throw std::invalid_argument("build_word_vocab: min_count must be >= 1, got " +
                                std::to_string(options.min_count));
  if (options.max_size < 0 ||
      (options.max_size > 0 && options.max_size < static_cast<int>(kSpecialTokens.size())))
    throw std::invalid_argument(
        "build_word_vocab: max_size must be 0 (no limit) or >= " + std::to_string(kSpecialTokens.size()) +
        ", got " + std::to_string(options.max_size));
  std::vector<std::pair<std::string, std::int64_t>> words;
  for (auto& [w, c] : count_words(sentences, options.do_lower_case))
    if (c >= options.min_count && !is_special_token(w)) words.emplace_back(w, c);
  std::sort(words.begin(), words.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second > b.second : a.first < b.first;
  });
  std::vector<std::string> tokens(kSpecialTokens.begin(), kSpecialTokens.end());
  for (auto& [w, c] : words) {
    if (options.max_size > 0 && static_cast<int>(tokens.size()) >= options.max_size) break;
    tokens.push_back(std::move(w));
  }
  return Vocabulary(std::move(tokens));
}

WordTokenizer::WordTokenizer(Vocabulary vocab, bool do_lower_case)
    : vocab_(std::move(vocab)), basic_(do_lower_case), special_(special_ids(vocab_)) {}

std::vector<std::string> WordTokenizer::tokenize(std::string_view text) const {
  std::vector<std::string> words = basic_.tokenize(text);
  for (std::string& w : words)
    if (!vocab_.contains(w)) w = std::string(kUnkToken);
  return words;
}

std::vector<int> WordTokenizer::encode(std::string_view text) const {
  std::vector<int> ids;
  for (const std::string& w : basic_.tokenize(text)) ids.push_back(vocab_.find(w).value_or(special_.unk));
  return ids;
}

std::string WordTokenizer::decode(const std::vector<int>& ids, const DetokenizeOptions& options) const {
  std::vector<std::string> tokens;
  tokens.reserve(ids.size());
  for (int id : ids) tokens.push_back(vocab_.token(id));
  return detokenize(tokens, options);
}

}  // namespace aben::text
