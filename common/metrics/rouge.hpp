#pragma once
// ROUGE-L as coco-caption (pycocoevalcap rouge.py): LCS of token sequences; precision and
// recall are each maximised over the references (independently), then
// F = (1 + beta^2) P R / (R + beta^2 P) with beta = 1.2; the corpus value is the mean over items.
// An empty candidate scores 0.
#include <cstdint>
#include <span>
#include <vector>

#include "aben/metrics/ngram.hpp"
#include "aben/metrics/types.hpp"

namespace aben::metrics {

inline constexpr double kRougeBeta = 1.2;

using RougeResult = MetricScores;

// Length of the longest common subsequence.
std::size_t lcs_length(std::span<const std::uint32_t> a, std::span<const std::uint32_t> b);
double rouge_l_item(std::span<const std::uint32_t> candidate,
                    const std::vector<std::vector<std::uint32_t>>& references, double beta = kRougeBeta);

RougeResult rouge_l_score(const EncodedCorpus& corpus, int threads = 0);
RougeResult rouge_l_score(const std::vector<TokenizedItem>& items, int threads = 0);

}  // namespace aben::metrics
