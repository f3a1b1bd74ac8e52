#pragma once
// CIDEr-D as coco-caption's Cider / CiderScorer (pycocoevalcap cider_scorer.py):
//   - n-grams n = 1..4, tf-idf vectors g = tf * (log(N) - log(max(1, df))) with df the number
//     of items whose references contain the n-gram and N the number of items evaluated;
//   - per n: clipped cosine sum(min(g_c, g_r) * g_r) / (|g_c| |g_r|), times the Gaussian length
//     penalty e^(-(delta^2) / (2 sigma^2)), sigma = 6, where delta is the difference of the
//     candidate and reference lengths *as the code measures them* (their bigram counts);
//   - averaged over n, divided by the number of references, times 10; mean over items.
// One item -> every idf is 0 -> CIDEr 0 (as the reference code).
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "aben/metrics/ngram.hpp"
#include "aben/metrics/types.hpp"

namespace aben::metrics {

inline constexpr double kCiderSigma = 6.0;

using CiderResult = MetricScores;

CiderResult cider_d_score(const EncodedCorpus& corpus, int threads = 0, double sigma = kCiderSigma);
CiderResult cider_d_score(const CorpusNGrams& counts, int threads = 0, double sigma = kCiderSigma);
CiderResult cider_d_score(const std::vector<TokenizedItem>& items, int threads = 0,
                          double sigma = kCiderSigma);

// CIDEr-D of sentences scored one at a time against a fixed corpus of references, with that
// corpus's document frequencies: the style reward of self-critical training (Rennie et al. 2017
// score their draws against the training references so). score(i, c) is cider_d_score's value
// for item i of a corpus of these references whose candidate i is c. Thread-safe to score.
class CiderD {
 public:
  // references: (items, references, tokens), tokenised as the metrics do (tokenizer.hpp).
  explicit CiderD(const std::vector<std::vector<std::vector<std::string>>>& references,
                  double sigma = kCiderSigma);
  ~CiderD();
  CiderD(CiderD&&) noexcept;
  CiderD& operator=(CiderD&&) noexcept;

  std::size_t size() const;  // items
  // Throws std::out_of_range when item >= size().
  double score(std::size_t item, const std::vector<std::string>& candidate) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aben::metrics
