#include "aben/metrics/cider.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "aben/metrics/numeric.hpp"
#include "aben/util/parallel.hpp"

namespace aben::metrics {
namespace {

using DocFreq = std::unordered_map<NGram, int, NGramHash>;

struct TfIdf {
  std::vector<double> value;  // one per entry of the counts, same order
  std::array<double, kMaxNGram> norm{};
  int length = 0;  // the reference code's "length": the number of bigrams
};

TfIdf counts2vec(const NGramCounts& counts, const DocFreq& df, double ref_len) {
  TfIdf v;
  v.value.reserve(counts.entries().size());
  std::array<double, kMaxNGram> sq{};
  for (const auto& e : counts.entries()) {
    auto it = df.find(e.gram);
    const double d = std::log(std::max(1.0, it == df.end() ? 0.0 : static_cast<double>(it->second)));
    const double g = static_cast<double>(e.count) * (ref_len - d);
    v.value.push_back(g);
    const auto n = static_cast<std::size_t>(e.gram.n - 1);
    sq[n] += std::pow(g, 2);
    if (n == 1) v.length += e.count;  // as the reference code: counts bigrams
  }
  for (std::size_t n = 0; n < kMaxNGram; ++n) v.norm[n] = std::sqrt(sq[n]);
  return v;
}

}  // namespace

CiderResult cider_d_score(const EncodedCorpus& corpus, int threads, double sigma) {
  const std::size_t n_items = corpus.candidates.size();
  CiderResult r;
  r.per_item.assign(n_items, 0.0);
  if (n_items == 0) return r;

  // Counts of every reference and candidate.
  std::vector<std::vector<NGramCounts>> ref_counts(n_items);
  std::vector<NGramCounts> cand_counts(n_items);
  util::parallel_for(n_items, threads, [&](std::size_t i) {
    cand_counts[i] = NGramCounts(corpus.candidates[i]);
    for (const auto& ref : corpus.references[i]) ref_counts[i].emplace_back(ref);
  });

  // Document frequency over the references of each item.
  DocFreq df;
  std::vector<NGram> seen;
  for (std::size_t i = 0; i < n_items; ++i) {
    seen.clear();
    for (const auto& rc : ref_counts[i])
      for (const auto& e : rc.entries()) seen.push_back(e.gram);
    std::sort(seen.begin(), seen.end());
    seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
    for (const auto& g : seen) ++df[g];
  }

  const double ref_len = std::log(static_cast<double>(n_items));
  const double two_sigma_sq = 2 * std::pow(sigma, 2);
  constexpr double kE = 2.718281828459045;  // numpy's np.e, raised with pow as the code does

  util::parallel_for(n_items, threads, [&](std::size_t i) {
    const auto& refs = ref_counts[i];
    if (refs.empty()) return;
    const TfIdf hyp = counts2vec(cand_counts[i], df, ref_len);
    const auto& hyp_entries = cand_counts[i].entries();
    std::array<double, kMaxNGram> score{};
    for (const auto& rc : refs) {
      const TfIdf ref = counts2vec(rc, df, ref_len);
      const double delta = static_cast<double>(hyp.length - ref.length);
      std::array<double, kMaxNGram> val{};
      for (std::size_t e = 0; e < hyp_entries.size(); ++e) {
        const auto& gram = hyp_entries[e].gram;
        const int at = rc.find(gram);
        if (at < 0) continue;  // the reference's value is 0: adds min(g, 0) * 0 = 0
        const double g_ref = ref.value[static_cast<std::size_t>(at)];
        val[static_cast<std::size_t>(gram.n - 1)] += std::min(hyp.value[e], g_ref) * g_ref;
      }
      for (std::size_t n = 0; n < kMaxNGram; ++n) {
        if (hyp.norm[n] != 0 && ref.norm[n] != 0) val[n] /= (hyp.norm[n] * ref.norm[n]);
        val[n] *= std::pow(kE, -std::pow(delta, 2) / two_sigma_sq);
        score[n] += val[n];
      }
    }
    double mean = 0.0;
    for (double s : score) mean += s;
    mean /= static_cast<double>(kMaxNGram);
    mean /= static_cast<double>(refs.size());
    mean *= 10.0;
    r.per_item[i] = mean;
  });
  r.corpus = numpy_mean(r.per_item);
  return r;
}

CiderResult cider_d_score(const std::vector<TokenizedItem>& items, int threads, double sigma) {
  return cider_d_score(encode_corpus(items), threads, sigma);
}

}  // namespace aben::metrics
