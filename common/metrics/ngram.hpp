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

  // The words as two 64-bit integers: equality, order and hash in a few integer operations
  // (the memcmp of the array's defaulted comparison was a quarter of BLEU + CIDEr-D).
  std::uint64_t head() const { return words[0] | (std::uint64_t{words[1]} << 32); }
  std::uint64_t tail() const { return words[2] | (std::uint64_t{words[3]} << 32); }
  friend bool operator==(const NGram& a, const NGram& b) {
    return a.head() == b.head() && a.tail() == b.tail() && a.n == b.n;
  }
  // Some strict order (not the lexicographic one): only used to sort for look-up and uniqueness.
  friend bool operator<(const NGram& a, const NGram& b) {
    if (a.head() != b.head()) return a.head() < b.head();
    if (a.tail() != b.tail()) return a.tail() < b.tail();
    return a.n < b.n;
  }
};

struct NGramHash {
  std::size_t operator()(const NGram& g) const {
    std::uint64_t h = (g.head() ^ (std::uint64_t{g.n} << 59)) * 0x9E3779B97F4A7C15ull;
    h ^= g.tail() * 0xC2B2AE3D27D4EB4Full;
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

// Dense ids of distinct n-grams (open addressing, linear probing), so that per-corpus tables
// (CIDEr-D's document frequencies) are plain arrays indexed by id.
class NGramIndex {
 public:
  static constexpr std::uint32_t kAbsent = 0xffffffffu;
  explicit NGramIndex(std::size_t expected = 1024);
  // The id of `gram`, a new one (= size() before the call) when it was absent.
  std::uint32_t intern(const NGram& gram);
  std::uint32_t find(const NGram& gram) const;  // kAbsent when absent
  std::size_t size() const { return grams_.size(); }

 private:
  void grow();
  std::vector<NGram> grams_;          // id -> gram
  std::vector<std::uint32_t> slots_;  // power-of-two table of ids, kAbsent = empty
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

// The n-gram counts of every sentence of a corpus, computed once for BLEU and CIDEr-D.
struct CorpusNGrams {
  std::vector<NGramCounts> candidates;               // (items)
  std::vector<std::vector<NGramCounts>> references;  // (items, refs)
};
CorpusNGrams count_corpus_ngrams(const EncodedCorpus& corpus, int threads = 0);

}  // namespace aben::metrics
