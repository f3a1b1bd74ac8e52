#pragma once
// CIDEr-D as coco-caption's Cider / CiderScorer (pycocoevalcap cider_scorer.py):
//   - n-grams n = 1..4, tf-idf vectors g = tf * (log(N) - log(max(1, df))) with df the number
//     of items whose references contain the n-gram and N the number of items evaluated;
//   - per n: clipped cosine sum(min(g_c, g_r) * g_r) / (|g_c| |g_r|), times the Gaussian length
//     penalty e^(-(delta^2) / (2 sigma^2)), sigma = 6, where delta is the difference of the
//     candidate and reference lengths *as the code measures them* (their bigram counts);
//   - averaged over n, divided by the number of references, times 10; mean over items.
// One item -> every idf is 0 -> CIDEr 0 (as the reference code).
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

}  // namespace aben::metrics
