#include "aben/metrics/rouge.hpp"

#include <algorithm>

#include "aben/metrics/numeric.hpp"
#include "aben/util/parallel.hpp"

namespace aben::metrics {

std::size_t lcs_length(std::span<const std::uint32_t> a, std::span<const std::uint32_t> b) {
  if (a.size() < b.size()) std::swap(a, b);
  // One row over the shorter sequence.
  std::vector<std::size_t> prev(b.size() + 1, 0), cur(b.size() + 1, 0);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      cur[j] = (a[i - 1] == b[j - 1]) ? prev[j - 1] + 1 : std::max(prev[j], cur[j - 1]);
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

double rouge_l_item(std::span<const std::uint32_t> candidate,
                    const std::vector<std::vector<std::uint32_t>>& references, double beta) {
  if (candidate.empty() || references.empty()) return 0.0;
  double prec_max = 0.0, rec_max = 0.0;
  for (const auto& ref : references) {
    const auto lcs = static_cast<double>(lcs_length(ref, candidate));
    prec_max = std::max(prec_max, lcs / static_cast<double>(candidate.size()));
    if (!ref.empty()) rec_max = std::max(rec_max, lcs / static_cast<double>(ref.size()));
  }
  if (prec_max == 0.0 || rec_max == 0.0) return 0.0;
  const double b2 = beta * beta;
  return ((1 + b2) * prec_max * rec_max) / (rec_max + b2 * prec_max);
}

RougeResult rouge_l_score(const EncodedCorpus& corpus, int threads) {
  const std::size_t n = corpus.candidates.size();
  RougeResult r;
  r.per_item.resize(n);
  util::parallel_for(n, threads, [&](std::size_t i) {
    r.per_item[i] = rouge_l_item(corpus.candidates[i], corpus.references[i]);
  });
  r.corpus = numpy_mean(r.per_item);
  return r;
}

RougeResult rouge_l_score(const std::vector<TokenizedItem>& items, int threads) {
  return rouge_l_score(encode_corpus(items), threads);
}

}  // namespace aben::metrics
