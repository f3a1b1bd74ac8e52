#pragma once
// Token-id n-grams (n = 1..4) and per-sentence n-gram counts, shared by BLEU and CIDEr.
// Counts keep the order in which pycocoevalcap's `precook` first inserts each n-gram
// (all unigrams by position, then bigrams, ...), so sums run in the reference order.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

namespace aben::metrics {

inline constexpr int kMaxNGram = 4;

struct NGram {
  std::array<std::uint32_t, kMaxNGram> words{};  // unused slots are 0
  std::uint8_t n = 0;
  friend bool operator==(const NGram&, const NGram&) = default;
  friend auto operator<=>(const NGram&, const NGram&) = default;
};

struct NGramHash {
  std::size_t operator()(const NGram& g) const {
    std::uint64_t h = 0x9E3779B97F4A7C15ull * (g.n + 1u);
    for (int i = 0; i < g.n; ++i) {
      h ^= g.words[static_cast<std::size_t>(i)] + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    }
    return static_cast<std::size_t>(h);
  }
};

// The n-grams of one sentence with their counts.
class NGramCounts {
 public:
  struct Entry {
    NGram gram;
    int count = 0;
  };
  NGramCounts() = default;
  NGramCounts(std::span<const std::uint32_t> tokens, int max_n = kMaxNGram);

  // Distinct n-grams in first-insertion order (by n, then by first position).
  const std::vector<Entry>& entries() const { return entries_; }
  // Index of `gram` in entries(), -1 when absent.
  int find(const NGram& gram) const;
  // Count of `gram` in the sentence, 0 when absent.
  int count(const NGram& gram) const {
    const int i = find(gram);
    return i < 0 ? 0 : entries_[static_cast<std::size_t>(i)].count;
  }

 private:
  // Short sentences (the usual case) are searched linearly within one n; longer ones
  // through an index sorted by gram.
  static constexpr std::size_t kLinearLimit = 48;  // tokens
  std::vector<Entry> entries_;
  std::array<std::uint32_t, kMaxNGram + 1>
      n_begin_{};                      // entries of n-grams of order k: [n_begin_[k-1], n_begin_[k])
  std::vector<std::uint32_t> sorted_;  // indices into entries_, sorted by gram (long sentences only)
};

// A corpus with every token replaced by an id into one vocabulary.
struct EncodedCorpus {
  std::vector<std::string> vocabulary;                              // id -> token
  std::vector<std::vector<std::uint32_t>> candidates;               // (items, tokens)
  std::vector<std::vector<std::vector<std::uint32_t>>> references;  // (items, refs, tokens)
};

struct TokenizedItem;  // types.hpp
EncodedCorpus encode_corpus(const std::vector<TokenizedItem>& items);

}  // namespace aben::metrics
