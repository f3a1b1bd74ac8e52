#include "aben/metrics/cider.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>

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

// The references of a corpus as CIDEr-D sees them: their n-gram ids and document frequencies
// (the number of items whose references contain an n-gram) and log(N) of the N items.
struct ReferenceTable {
  NGramIndex index;  // grows: a corpus has far fewer distinct n-grams than occurrences
  std::vector<std::vector<std::vector<std::uint32_t>>> ids;  // (items, refs, entries)
  std::vector<int> df;
  double ref_len = 0;
};

ReferenceTable reference_table(const std::vector<std::vector<NGramCounts>>& ref_counts) {
  const std::size_t n_items = ref_counts.size();
  ReferenceTable t;
  t.ids.resize(n_items);
  std::vector<std::size_t> last_item;  // the item that counted an id last
  for (std::size_t i = 0; i < n_items; ++i) {
    for (const auto& rc : ref_counts[i]) {
      auto& ids = t.ids[i].emplace_back();
      ids.reserve(rc.entries().size());
      for (const auto& e : rc.entries()) {
        const std::uint32_t id = t.index.intern(e.gram);
        if (id == t.df.size()) {
          t.df.push_back(0);
          last_item.push_back(n_items);
        }
        if (last_item[id] != i) {
          last_item[id] = i;
          ++t.df[id];
        }
        ids.push_back(id);
      }
    }
  }
  t.ref_len = n_items ? std::log(static_cast<double>(n_items)) : 0.0;
  return t;
}

// CIDEr-D of one candidate against item `item`'s references in table `t`.
double item_score(const NGramCounts& hyp_counts, const std::vector<NGramCounts>& refs,
                  const ReferenceTable& t, std::size_t item, double sigma) {
  if (refs.empty()) return 0.0;
  const double two_sigma_sq = 2 * std::pow(sigma, 2);
  constexpr double kE = 2.718281828459045;  // numpy's np.e, raised with pow as the code does
  const auto& hyp_entries = hyp_counts.entries();
  std::vector<std::uint32_t> hyp_ids(hyp_entries.size());
  for (std::size_t e = 0; e < hyp_entries.size(); ++e) hyp_ids[e] = t.index.find(hyp_entries[e].gram);
  const TfIdf hyp = counts2vec(hyp_counts, hyp_ids, t.df, t.ref_len);
  std::array<double, kMaxNGram> score{};
  for (std::size_t k = 0; k < refs.size(); ++k) {
    const auto& ids = t.ids[item][k];
    const TfIdf ref = counts2vec(refs[k], ids, t.df, t.ref_len);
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
  return mean * 10.0;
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
  const ReferenceTable table = reference_table(counts.references);
  util::parallel_for(n_items, threads, [&](std::size_t i) {
    r.per_item[i] = item_score(counts.candidates[i], counts.references[i], table, i, sigma);
  });
  r.corpus = numpy_mean(r.per_item);
  return r;
}

struct CiderD::Impl {
  std::unordered_map<std::string, std::uint32_t> vocabulary;  // the references' words
  std::vector<std::vector<NGramCounts>> references;           // (items, refs)
  ReferenceTable table;
  double sigma = kCiderSigma;
};

CiderD::CiderD(const std::vector<std::vector<std::vector<std::string>>>& references, double sigma)
    : impl_(std::make_unique<Impl>()) {
  impl_->sigma = sigma;
  impl_->references.resize(references.size());
  for (std::size_t i = 0; i < references.size(); ++i) {
    for (const auto& ref : references[i]) {
      std::vector<std::uint32_t> ids;
      ids.reserve(ref.size());
      for (const auto& word : ref)
        ids.push_back(
            impl_->vocabulary.try_emplace(word, static_cast<std::uint32_t>(impl_->vocabulary.size()))
                .first->second);
      impl_->references[i].emplace_back(ids);
    }
  }
  impl_->table = reference_table(impl_->references);
}

CiderD::~CiderD() = default;
CiderD::CiderD(CiderD&&) noexcept = default;
CiderD& CiderD::operator=(CiderD&&) noexcept = default;

std::size_t CiderD::size() const { return impl_->references.size(); }

double CiderD::score(std::size_t item, const std::vector<std::string>& candidate) const {
  if (item >= size())
    throw std::out_of_range("CIDEr-D: item " + std::to_string(item) + " of " + std::to_string(size()));
  // Words in no reference get ids of their own past the vocabulary: they match nothing, but
  // count in the candidate's length and norm as in a corpus that holds them.
  std::unordered_map<std::string, std::uint32_t> unseen;
  std::vector<std::uint32_t> ids;
  ids.reserve(candidate.size());
  for (const auto& word : candidate) {
    if (const auto it = impl_->vocabulary.find(word); it != impl_->vocabulary.end()) {
      ids.push_back(it->second);
      continue;
    }
    const auto next = static_cast<std::uint32_t>(impl_->vocabulary.size() + unseen.size());
    ids.push_back(unseen.try_emplace(word, next).first->second);
  }
  return item_score(NGramCounts(ids), impl_->references[item], impl_->table, item, impl_->sigma);
}

CiderResult cider_d_score(const std::vector<TokenizedItem>& items, int threads, double sigma) {
  return cider_d_score(encode_corpus(items), threads, sigma);
}

}  // namespace aben::metrics
