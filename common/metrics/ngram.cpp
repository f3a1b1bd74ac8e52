#include "aben/metrics/ngram.hpp"

#include <algorithm>

#include "aben/metrics/types.hpp"
#include "aben/util/parallel.hpp"

namespace aben::metrics {

NGramCounts::NGramCounts(std::span<const std::uint32_t> tokens, int max_n) {
  const auto len = tokens.size();
  const bool linear = len <= kLinearLimit;
  struct Occurrence {
    NGram gram;
    std::uint32_t order;  // insertion order of this occurrence
  };
  std::vector<Occurrence> all;  // long sentences only
  std::uint32_t order = 0;
  std::size_t occurrences = 0;  // an upper bound of the distinct n-grams, reserved exactly
  for (std::size_t k = 1; k <= static_cast<std::size_t>(std::min(max_n, kMaxNGram)) && k <= len; ++k)
    occurrences += len - k + 1;
  if (linear) entries_.reserve(occurrences);
  for (int k = 1; k <= kMaxNGram; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    n_begin_[uk - 1] = static_cast<std::uint32_t>(linear ? entries_.size() : all.size());
    if (k > max_n || len < uk) continue;
    for (std::size_t i = 0; i + uk <= len; ++i) {
      NGram g;
      g.n = static_cast<std::uint8_t>(k);
      for (std::size_t j = 0; j < uk; ++j) g.words[j] = tokens[i + j];
      if (linear) {
        bool found = false;
        for (std::size_t e = n_begin_[uk - 1]; e < entries_.size(); ++e) {
          if (entries_[e].gram == g) {
            ++entries_[e].count;
            found = true;
            break;
          }
        }
        if (!found) entries_.push_back({g, 1});
      } else {
        all.push_back({g, order++});
      }
    }
  }
  if (linear) {
    n_begin_[kMaxNGram] = static_cast<std::uint32_t>(entries_.size());
    return;
  }
  std::sort(all.begin(), all.end(), [](const Occurrence& a, const Occurrence& b) {
    return a.gram != b.gram ? a.gram < b.gram : a.order < b.order;
  });
  // One entry per distinct gram, remembering its first insertion.
  struct Distinct {
    Entry entry;
    std::uint32_t first;
  };
  std::vector<Distinct> distinct;
  for (std::size_t i = 0; i < all.size();) {
    std::size_t j = i;
    while (j < all.size() && all[j].gram == all[i].gram) ++j;
    distinct.push_back({{all[i].gram, static_cast<int>(j - i)}, all[i].order});
    i = j;
  }
  // distinct is sorted by gram; entries_ is in insertion order (which is grouped by n).
  std::vector<std::uint32_t> by_first(distinct.size());
  for (std::uint32_t i = 0; i < by_first.size(); ++i) by_first[i] = i;
  std::sort(by_first.begin(), by_first.end(),
            [&](std::uint32_t a, std::uint32_t b) { return distinct[a].first < distinct[b].first; });
  entries_.resize(distinct.size());
  sorted_.resize(distinct.size());
  for (std::uint32_t pos = 0; pos < by_first.size(); ++pos) {
    entries_[pos] = distinct[by_first[pos]].entry;
    sorted_[by_first[pos]] = pos;
  }
  n_begin_.fill(static_cast<std::uint32_t>(entries_.size()));
  for (std::size_t e = entries_.size(); e-- > 0;)
    n_begin_[static_cast<std::size_t>(entries_[e].gram.n - 1)] = static_cast<std::uint32_t>(e);
  for (std::size_t k = kMaxNGram; k-- > 0;) n_begin_[k] = std::min(n_begin_[k], n_begin_[k + 1]);
}

int NGramCounts::find(const NGram& gram) const {
  if (gram.n < 1 || gram.n > kMaxNGram) return -1;
  if (sorted_.empty()) {
    for (std::size_t e = n_begin_[gram.n - 1]; e < n_begin_[gram.n]; ++e)
      if (entries_[e].gram == gram) return static_cast<int>(e);
    return -1;
  }
  auto it = std::lower_bound(sorted_.begin(), sorted_.end(), gram,
                             [&](std::uint32_t idx, const NGram& g) { return entries_[idx].gram < g; });
  if (it == sorted_.end() || entries_[*it].gram != gram) return -1;
  return static_cast<int>(*it);
}

NGramIndex::NGramIndex(std::size_t expected) {
  std::size_t capacity = 16;
  while (capacity < 2 * expected) capacity *= 2;
  slots_.assign(capacity, kAbsent);
  grams_.reserve(expected);
}

std::uint32_t NGramIndex::find(const NGram& gram) const {
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t s = NGramHash{}(gram)&mask;; s = (s + 1) & mask) {
    const std::uint32_t id = slots_[s];
    if (id == kAbsent || grams_[id] == gram) return id;
  }
}

std::uint32_t NGramIndex::intern(const NGram& gram) {
  if (2 * (grams_.size() + 1) > slots_.size()) grow();  // load factor <= 1/2
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t s = NGramHash{}(gram)&mask;; s = (s + 1) & mask) {
    const std::uint32_t id = slots_[s];
    if (id != kAbsent && grams_[id] == gram) return id;
    if (id == kAbsent) {
      slots_[s] = static_cast<std::uint32_t>(grams_.size());
      grams_.push_back(gram);
      return slots_[s];
    }
  }
}

void NGramIndex::grow() {
  slots_.assign(slots_.size() * 2, kAbsent);
  const std::size_t mask = slots_.size() - 1;
  for (std::uint32_t id = 0; id < grams_.size(); ++id) {
    std::size_t s = NGramHash{}(grams_[id]) & mask;
    while (slots_[s] != kAbsent) s = (s + 1) & mask;
    slots_[s] = id;
  }
}

EncodedCorpus encode_corpus(const std::vector<TokenizedItem>& items) {
  EncodedCorpus out;
  std::unordered_map<std::string, std::uint32_t> ids;
  auto encode = [&](const std::vector<std::string>& tokens) {
    std::vector<std::uint32_t> v;
    v.reserve(tokens.size());
    for (const auto& t : tokens) {
      auto [it, inserted] = ids.try_emplace(t, static_cast<std::uint32_t>(out.vocabulary.size()));
      if (inserted) out.vocabulary.push_back(t);
      v.push_back(it->second);
    }
    return v;
  };
  out.candidates.reserve(items.size());
  out.references.reserve(items.size());
  for (const auto& item : items) {
    out.candidates.push_back(encode(item.candidate));
    auto& refs = out.references.emplace_back();
    for (const auto& r : item.references) refs.push_back(encode(r));
  }
  return out;
}

CorpusNGrams count_corpus_ngrams(const EncodedCorpus& corpus, int threads) {
  const std::size_t n = corpus.candidates.size();
  CorpusNGrams out;
  out.candidates.resize(n);
  out.references.resize(n);
  util::parallel_for(n, threads, [&](std::size_t i) {
    out.candidates[i] = NGramCounts(corpus.candidates[i]);
    out.references[i].reserve(corpus.references[i].size());
    for (const auto& ref : corpus.references[i]) out.references[i].emplace_back(ref);
  });
  return out;
}

}  // namespace aben::metrics
