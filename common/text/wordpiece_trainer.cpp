#include "aben/text/wordpiece_trainer.hpp"

#include <algorithm>
#include <optional>
#include <set>
#include <stdexcept>
#include <unordered_map>

#include "aben/text/special_tokens.hpp"
#include "aben/text/tokenizer.hpp"
#include "aben/text/unicode.hpp"
#include "aben/util/log.hpp"
#include "aben/util/progress.hpp"

namespace aben::text {
namespace {

using u128 = unsigned __int128;

std::uint64_t pair_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}
int key_first(std::uint64_t k) { return static_cast<int>(k >> 32); }
int key_second(std::uint64_t k) { return static_cast<int>(k & 0xFFFFFFFFu); }

struct Word {
  std::vector<int> symbols;  // token ids, in order
  std::int64_t count = 0;
};

class Trainer {
 public:
  Trainer(const std::map<std::string, std::int64_t>& word_counts, const WordpieceTrainerOptions& options)
      : options_(options) {
    for (std::string_view s : kSpecialTokens) add_token(std::string(s));
    // The alphabet: every character of the kept words.
    std::set<char32_t> alphabet;
    std::vector<std::pair<std::u32string, std::int64_t>> kept;
    for (const auto& [word, count] : word_counts) {
      if (count < options.min_word_count) continue;
      std::u32string cps = utf8_decode(word);
      if (cps.empty() || cps.size() > static_cast<std::size_t>(options.max_word_chars)) continue;
      alphabet.insert(cps.begin(), cps.end());
      kept.emplace_back(std::move(cps), count);
    }
    for (char32_t c : alphabet) add_token(utf8_encode(std::u32string(1, c)));
    for (char32_t c : alphabet)
      add_token(std::string(kContinuationPrefix) + utf8_encode(std::u32string(1, c)));
    for (auto& [cps, count] : kept) {
      Word w;
      w.count = count;
      for (std::size_t i = 0; i < cps.size(); ++i) {
        const std::string ch = utf8_encode(std::u32string(1, cps[i]));
        w.symbols.push_back(ids_.at(i == 0 ? ch : std::string(kContinuationPrefix) + ch));
      }
      words_.push_back(std::move(w));
    }
    token_counts_.assign(tokens_.size(), 0);
    for (int wi = 0; wi < static_cast<int>(words_.size()); ++wi) add_word(wi);
  }

  Vocabulary run() {
    const int target = options_.vocab_size;
    if (static_cast<int>(tokens_.size()) > target)
      log::warn("train_wordpiece: the special tokens and the ", (tokens_.size() - kSpecialTokens.size()) / 2,
                "-character alphabet (", tokens_.size(), " tokens) already exceed vocab_size ", target,
                "; keeping them all");
    std::optional<ProgressBar> bar;
    if (options_.show_progress && static_cast<int>(tokens_.size()) < target)
      bar.emplace("wordpiece merges", target - static_cast<std::int64_t>(tokens_.size()));
    while (static_cast<int>(tokens_.size()) < target) {
      const std::optional<std::uint64_t> best = best_pair();
      if (!best) break;  // every word is a single token
      const std::size_t before = tokens_.size();
      merge(*best);
      if (bar && tokens_.size() > before) bar->advance(1);
    }
    if (bar) bar->finish();
    return Vocabulary(tokens_);
  }

 private:
  int add_token(const std::string& token) {
    auto [it, inserted] = ids_.try_emplace(token, static_cast<int>(tokens_.size()));
    if (inserted) {
      tokens_.push_back(token);
      token_counts_.push_back(0);
    }
    return it->second;
  }

  // Adds (sign = +1) or removes (sign = -1) a word's contribution to the token and pair counts.
  void account(int wi, int sign) {
    const Word& w = words_[static_cast<std::size_t>(wi)];
    const std::int64_t c = sign * w.count;
    for (std::size_t i = 0; i < w.symbols.size(); ++i) {
      token_counts_[static_cast<std::size_t>(w.symbols[i])] += c;
      if (i + 1 < w.symbols.size()) {
        const std::uint64_t k = pair_key(w.symbols[i], w.symbols[i + 1]);
        auto it = pair_counts_.find(k);
        if (sign > 0) {
          if (it == pair_counts_.end()) it = pair_counts_.emplace(k, 0).first;
          it->second += c;
          auto& list = pair_words_[k];
          if (list.empty() || list.back() != wi) list.push_back(wi);
        } else {
          it->second += c;
          if (it->second == 0) pair_counts_.erase(it);
        }
      }
    }
  }
  void add_word(int wi) { account(wi, +1); }

  // True when score(a) > score(b), or equal scores and a's strings come first.
  bool better(std::uint64_t ka, std::int64_t ca, std::uint64_t kb, std::int64_t cb) const {
    const auto cnt = [&](int t) { return static_cast<u128>(token_counts_[static_cast<std::size_t>(t)]); };
    // ca / (x_a * y_a) vs cb / (x_b * y_b)  <=>  ca * x_b * y_b vs cb * x_a * y_a (all positive).
    // Counts stay below 2^40 in practice, so the products fit in 128 bits.
    const u128 lhs = static_cast<u128>(ca) * cnt(key_first(kb)) * cnt(key_second(kb));
    const u128 rhs = static_cast<u128>(cb) * cnt(key_first(ka)) * cnt(key_second(ka));
    if (lhs != rhs) return lhs > rhs;
    const std::string& a1 = tokens_[static_cast<std::size_t>(key_first(ka))];
    const std::string& b1 = tokens_[static_cast<std::size_t>(key_first(kb))];
    if (a1 != b1) return a1 < b1;
    return tokens_[static_cast<std::size_t>(key_second(ka))] <
           tokens_[static_cast<std::size_t>(key_second(kb))];
  }

  std::optional<std::uint64_t> best_pair() const {
    std::optional<std::uint64_t> best;
    std::int64_t best_count = 0;
    for (const auto& [k, c] : pair_counts_) {
      if (c <= 0) continue;
      if (!best || better(k, c, *best, best_count)) {
        best = k;
        best_count = c;
      }
    }
    return best;
  }

  void merge(std::uint64_t key) {
    const int a = key_first(key), b = key_second(key);
    std::string_view b_str = tokens_[static_cast<std::size_t>(b)];
    if (b_str.starts_with(kContinuationPrefix)) b_str.remove_prefix(kContinuationPrefix.size());
    const int m = add_token(tokens_[static_cast<std::size_t>(a)] + std::string(b_str));
    std::vector<int> candidates = std::move(pair_words_[key]);
    pair_words_.erase(key);
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    for (int wi : candidates) {
      std::vector<int>& s = words_[static_cast<std::size_t>(wi)].symbols;
      bool has = false;
      for (std::size_t i = 0; i + 1 < s.size() && !has; ++i) has = s[i] == a && s[i + 1] == b;
      if (!has) continue;  // a stale entry: an earlier merge consumed the pair
      account(wi, -1);
      std::vector<int> merged;
      merged.reserve(s.size());
      for (std::size_t i = 0; i < s.size(); ++i) {
        if (i + 1 < s.size() && s[i] == a && s[i + 1] == b) {
          merged.push_back(m);
          ++i;
        } else {
          merged.push_back(s[i]);
        }
      }
      s = std::move(merged);
      account(wi, +1);
    }
    pair_counts_.erase(key);
  }

  WordpieceTrainerOptions options_;
  std::vector<std::string> tokens_;  // (vocab) id -> token
  std::unordered_map<std::string, int> ids_;
  std::vector<std::int64_t> token_counts_;  // (vocab) occurrences in the current segmentation
  std::vector<Word> words_;
  std::unordered_map<std::uint64_t, std::int64_t> pair_counts_;
  std::unordered_map<std::uint64_t, std::vector<int>> pair_words_;  // pair -> words that may hold it
};

}  // namespace

std::map<std::string, std::int64_t> count_words(const std::vector<std::string>& sentences,
                                                bool do_lower_case) {
  const BasicTokenizer basic(do_lower_case);
  std::map<std::string, std::int64_t> counts;
  for (const std::string& s : sentences)
    for (std::string& w : basic.tokenize(s)) ++counts[std::move(w)];
  return counts;
}

Vocabulary train_wordpiece_from_counts(const std::map<std::string, std::int64_t>& word_counts,
                                       const WordpieceTrainerOptions& options) {
  if (options.vocab_size < 1)
    throw std::invalid_argument("train_wordpiece: vocab_size must be >= 1, got " +
                                std::to_string(options.vocab_size));
  if (options.min_word_count < 1)
    throw std::invalid_argument("train_wordpiece: min_word_count must be >= 1, got " +
                                std::to_string(options.min_word_count));
  if (options.max_word_chars < 1)
    throw std::invalid_argument("train_wordpiece: max_word_chars must be >= 1, got " +
                                std::to_string(options.max_word_chars));
  for (const auto& [w, c] : word_counts)
    if (c < 0) throw std::invalid_argument("train_wordpiece: word '" + w + "' has a negative count");
  return Trainer(word_counts, options).run();
}

Vocabulary train_wordpiece(const std::vector<std::string>& sentences,
                           const WordpieceTrainerOptions& options) {
  return train_wordpiece_from_counts(count_words(sentences, options.do_lower_case), options);
}

}  // namespace aben::text
