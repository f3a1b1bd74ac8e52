#include "aben/metrics/bleu.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "aben/util/parallel.hpp"

namespace aben::metrics {

BleuStats& BleuStats::operator+=(const BleuStats& o) {
  testlen += o.testlen;
  reflen += o.reflen;
  for (std::size_t k = 0; k < 4; ++k) {
    guess[k] += o.guess[k];
    correct[k] += o.correct[k];
  }
  return *this;
}

BleuStats bleu_item_stats(std::span<const std::uint32_t> candidate,
                          const std::vector<std::vector<std::uint32_t>>& references) {
  std::vector<NGramCounts> ref_counts;
  ref_counts.reserve(references.size());
  for (const auto& ref : references) ref_counts.emplace_back(ref);
  return bleu_item_stats(candidate, references, NGramCounts(candidate), ref_counts);
}

BleuStats bleu_item_stats(std::span<const std::uint32_t> candidate,
                          const std::vector<std::vector<std::uint32_t>>& references,
                          const NGramCounts& candidate_counts,
                          const std::vector<NGramCounts>& reference_counts) {
  BleuStats s;
  const auto testlen = static_cast<std::int64_t>(candidate.size());
  s.testlen = testlen;
  // Closest reference length, ties -> shorter: min over (|l - testlen|, l).
  bool first = true;
  std::int64_t best_diff = 0;
  for (const auto& ref : references) {
    const auto l = static_cast<std::int64_t>(ref.size());
    const std::int64_t d = std::llabs(l - testlen);
    if (first || d < best_diff || (d == best_diff && l < s.reflen)) {
      best_diff = d;
      s.reflen = l;
      first = false;
    }
  }
  for (std::size_t k = 0; k < 4; ++k)
    s.guess[k] = std::max<std::int64_t>(0, testlen - static_cast<std::int64_t>(k));

  // Clipped counts: min(candidate count, max count over the references).
  for (const auto& e : candidate_counts.entries()) {
    int ref_count = 0;
    for (const auto& rc : reference_counts) ref_count = std::max(ref_count, rc.count(e.gram));
    s.correct[static_cast<std::size_t>(e.gram.n - 1)] += std::min(ref_count, e.count);
  }
  return s;
}

std::array<double, 4> bleu_from_stats(const BleuStats& s) {
  constexpr double kSmall = 1e-9;
  constexpr double kTiny = 1e-15;
  std::array<double, 4> out{};
  double bleu = 1.0;
  for (std::size_t k = 0; k < 4; ++k) {
    bleu *= (static_cast<double>(s.correct[k]) + kTiny) / (static_cast<double>(s.guess[k]) + kSmall);
    out[k] = std::pow(bleu, 1.0 / static_cast<double>(k + 1));
  }
  const double ratio = (static_cast<double>(s.testlen) + kTiny) / (static_cast<double>(s.reflen) + kSmall);
  if (ratio < 1.0) {
    for (auto& v : out) v *= std::exp(1.0 - 1.0 / ratio);
  }
  return out;
}

BleuResult bleu_score(const EncodedCorpus& corpus, int threads) {
  return bleu_score(corpus, count_corpus_ngrams(corpus, threads), threads);
}

BleuResult bleu_score(const EncodedCorpus& corpus, const CorpusNGrams& counts, int threads) {
  const std::size_t n = corpus.candidates.size();
  BleuResult r;
  r.item_stats.resize(n);
  r.per_item.resize(n);
  util::parallel_for(n, threads, [&](std::size_t i) {
    r.item_stats[i] = bleu_item_stats(corpus.candidates[i], corpus.references[i], counts.candidates[i],
                                      counts.references[i]);
    r.per_item[i] = bleu_from_stats(r.item_stats[i]);
  });
  for (const auto& s : r.item_stats) r.stats += s;
  r.corpus = bleu_from_stats(r.stats);
  return r;
}

BleuResult bleu_score(const std::vector<TokenizedItem>& items, int threads) {
  return bleu_score(encode_corpus(items), threads);
}

}  // namespace aben::metrics
