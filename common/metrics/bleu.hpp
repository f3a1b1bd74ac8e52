#pragma once
// BLEU-1..4 exactly as coco-caption's BleuScorer (pycocoevalcap bleu_scorer.py), option
// 'closest': the effective reference length of each candidate is the reference length
// closest to it (ties -> the shorter); corpus BLEU comes from the summed clipped n-gram
// counts; 1e-15 is added to numerators and 1e-9 to denominators; the geometric mean is
// built incrementally with pow(p1*...*pk, 1/k) and the brevity factor exp(1 - 1/ratio) is
// applied when ratio = (testlen + 1e-15) / (reflen + 1e-9) < 1, per item and for the corpus.
#include <array>
#include <cstdint>
#include <vector>

#include "aben/metrics/ngram.hpp"
#include "aben/metrics/types.hpp"

namespace aben::metrics {

struct BleuStats {
  std::int64_t testlen = 0;
  std::int64_t reflen = 0;
  std::array<std::int64_t, 4> guess{};
  std::array<std::int64_t, 4> correct{};
  BleuStats& operator+=(const BleuStats& o);
  friend bool operator==(const BleuStats&, const BleuStats&) = default;
};

struct BleuResult {
  std::array<double, 4> corpus{};               // Bleu_1..Bleu_4
  BleuStats stats;                              // summed over the corpus
  std::vector<std::array<double, 4>> per_item;  // pycocoevalcap's sentence-level values
  std::vector<BleuStats> item_stats;
};

// Statistics of one candidate against its references.
BleuStats bleu_item_stats(std::span<const std::uint32_t> candidate,
                          const std::vector<std::vector<std::uint32_t>>& references);
// The same from the sentences' n-gram counts (lengths from the token sequences).
BleuStats bleu_item_stats(std::span<const std::uint32_t> candidate,
                          const std::vector<std::vector<std::uint32_t>>& references,
                          const NGramCounts& candidate_counts,
                          const std::vector<NGramCounts>& reference_counts);
// BLEU-1..4 from statistics (used for a sentence and for the corpus).
std::array<double, 4> bleu_from_stats(const BleuStats& stats);

BleuResult bleu_score(const EncodedCorpus& corpus, int threads = 0);
BleuResult bleu_score(const EncodedCorpus& corpus, const CorpusNGrams& counts, int threads = 0);
BleuResult bleu_score(const std::vector<TokenizedItem>& items, int threads = 0);

}  // namespace aben::metrics
