#include "aben/metrics/cider.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "aben/metrics/numeric.hpp"
#include "aben/util/parallel.hpp"

namespace aben::metrics {
namespace {

struct TfIdf {
  std::vector<double> value;  // one per entry of the counts, same order
  std::array<double, kMaxNGram> norm{};
  int length = 0;  // the reference code's "length": the number of bigrams
};

// `ids`: the NGramIndex id of each entry of `counts` (kAbsent: in no reference, df 0).
TfIdf counts2vec(const NGramCounts& counts, const std::vector<std::uint32_t>& ids, const std::vector<int>& df,
                 double ref_len) {
  TfIdf v;
  v.value.reserve(counts.entries().size());
  std::array<double, kMaxNGram> sq{};
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const auto& e = counts.entries()[k];
    const double doc_freq = ids[k] == NGramIndex::kAbsent ? 0.0 : static_cast<double>(df[ids[k]]);
    const double d = std::log(std::max(1.0, doc_freq));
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
  return cider_d_score(count_corpus_ngrams(corpus, threads), threads, sigma);
}

CiderResult cider_d_score(const CorpusNGrams& counts, int threads, double sigma) {
  const std::size_t n_items = counts.candidates.size();
  CiderResult r;
  r.per_item.assign(n_items, 0.0);
  if (n_items == 0) return r;
  const auto& ref_counts = counts.references;
  const auto& cand_counts = counts.candidates;

  // Ids of the references' n-grams, and their document frequency: the number of items whose
  // references contain them (last_item: the item that counted an id last).
  NGramIndex index;  // grows: a corpus has far fewer distinct n-grams than occurrences
  std::vector<std::vector<std::vector<std::uint32_t>>> ref_ids(n_items);
  std::vector<int> df;
  std::vector<std::size_t> last_item;
  for (std::size_t i = 0; i < n_items; ++i) {
    for (const auto& rc : ref_counts[i]) {
      auto& ids = ref_ids[i].emplace_back();
      ids.reserve(rc.entries().size());
      for (const auto& e : rc.entries()) {
        const std::uint32_t id = index.intern(e.gram);
        if (id == df.size()) {
          df.push_back(0);
          last_item.push_back(n_items);
        }
        if (last_item[id] != i) {
          last_item[id] = i;
          ++df[id];
        }
        ids.push_back(id);
      }
    }
  }

  const double ref_len = std::log(static_cast<double>(n_items));
  const double two_sigma_sq = 2 * std::pow(sigma, 2);
  constexpr double kE = 2.718281828459045;  // numpy's np.e, raised with pow as the code does

  util::parallel_for(n_items, threads, [&](std::size_t i) {
    const auto& refs = ref_counts[i];
    if (refs.empty()) return;
    const auto& hyp_entries = cand_counts[i].entries();
    std::vector<std::uint32_t> hyp_ids(hyp_entries.size());
    for (std::size_t e = 0; e < hyp_entries.size(); ++e) hyp_ids[e] = index.find(hyp_entries[e].gram);
    const TfIdf hyp = counts2vec(cand_counts[i], hyp_ids, df, ref_len);
    std::array<double, kMaxNGram> score{};
    for (std::size_t k = 0; k < refs.size(); ++k) {
      const auto& ids = ref_ids[i][k];
      const TfIdf ref = counts2vec(refs[k], ids, df, ref_len);
      const double delta = static_cast<double>(hyp.length - ref.length);
      std::array<double, kMaxNGram> val{};
      for (std::size_t e = 0; e < hyp_entries.size(); ++e) {
        // The candidate's n-grams in this reference, in the candidate's order; one in no
        // reference adds min(g, 0) * 0 = 0. A reference's entries are few: a linear search on ids.
        if (hyp_ids[e] == NGramIndex::kAbsent) continue;
        const auto at = std::find(ids.begin(), ids.end(), hyp_ids[e]);
        if (at == ids.end()) continue;
        const double g_ref = ref.value[static_cast<std::size_t>(at - ids.begin())];
        val[static_cast<std::size_t>(hyp_entries[e].gram.n - 1)] += std::min(hyp.value[e], g_ref) * g_ref;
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
