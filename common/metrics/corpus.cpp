#include "aben/metrics/corpus.hpp"

#include <chrono>
#include <stdexcept>

#include "aben/metrics/cider.hpp"
#include "aben/metrics/rouge.hpp"
#include "aben/metrics/tokenizer.hpp"
#include "aben/util/parallel.hpp"

namespace aben::metrics {

namespace {

// The member of `s` (ItemScores or CorpusScores) that holds the metric called `name`, or nullptr.
template <typename Scores>
const double* metric_member(const Scores& s, std::string_view name) {
  if (name == "Bleu_1") return &s.bleu[0];
  if (name == "Bleu_2") return &s.bleu[1];
  if (name == "Bleu_3") return &s.bleu[2];
  if (name == "Bleu_4") return &s.bleu[3];
  if (name == "METEOR") return &s.meteor;
  if (name == "ROUGE_L") return &s.rouge_l;
  if (name == "CIDEr") return &s.cider;
  return nullptr;
}

// Seconds since the previous call (the first call: since construction).
class Stopwatch {
 public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

double ItemScores::get(std::string_view metric) const {
  if (const double* v = metric_member(*this, metric)) return *v;
  throw std::invalid_argument("ItemScores::get: unknown metric '" + std::string(metric) +
                              "' (expected Bleu_1..Bleu_4, METEOR, ROUGE_L, CIDEr)");
}

TokenizedItem tokenize_item(const CaptionItem& item) {
  TokenizedItem t;
  t.candidate = tokenize(item.candidate);
  t.references.reserve(item.references.size());
  for (const auto& r : item.references) t.references.push_back(tokenize(r));
  return t;
}

double CorpusScores::get(std::string_view metric) const {
  if (const double* v = metric_member(*this, metric)) return *v;
  throw std::invalid_argument("CorpusScores::get: unknown metric '" + std::string(metric) +
                              "' (expected Bleu_1..Bleu_4, METEOR, ROUGE_L, CIDEr)");
}

CorpusScores score_corpus(const std::vector<CaptionItem>& items, const ScoreOptions& options) {
  const std::size_t n = items.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (items[i].references.empty())
      throw std::invalid_argument("score_corpus: item " + std::to_string(i) + " (id '" + items[i].id +
                                  "') has no references");
  }
  CorpusScores out;
  out.n_items = n;
  Stopwatch watch;
  // The token strings are freed before scoring, whose allocations then reuse their memory
  // instead of faulting in fresh pages.
  const EncodedCorpus corpus = [&] {
    std::vector<TokenizedItem> tokenized(n);
    util::parallel_for(n, options.threads, [&](std::size_t i) { tokenized[i] = tokenize_item(items[i]); });
    return encode_corpus(tokenized);
  }();
  out.timings.tokenize = watch.lap();

  const CorpusNGrams ngrams = count_corpus_ngrams(corpus, options.threads);  // shared by BLEU and CIDEr-D
  const BleuResult bleu = bleu_score(corpus, ngrams, options.threads);
  out.bleu = bleu.corpus;
  out.bleu_stats = bleu.stats;
  out.timings.bleu = watch.lap();
  const RougeResult rouge = rouge_l_score(corpus, options.threads);
  out.rouge_l = rouge.corpus;
  out.timings.rouge = watch.lap();
  const CiderResult cider = cider_d_score(ngrams, options.threads);
  out.cider = cider.corpus;
  out.timings.cider = watch.lap();

  MeteorResult meteor;
  if (options.compute_meteor) {
    MeteorScorer scorer(options.meteor);
    meteor = scorer.score(corpus, options.threads, options.show_progress);
    out.meteor = meteor.corpus;
    out.meteor_stats = meteor.stats;
    out.meteor_variant = options.meteor.name;
    out.timings.meteor = watch.lap();
  }

  if (options.per_item) {
    out.items.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      auto& s = out.items[i];
      s.id = items[i].id;
      s.bleu = bleu.per_item[i];
      s.rouge_l = rouge.per_item[i];
      s.cider = cider.per_item[i];
      if (options.compute_meteor) s.meteor = meteor.per_item[i];
    }
  }
  return out;
}

}  // namespace aben::metrics
