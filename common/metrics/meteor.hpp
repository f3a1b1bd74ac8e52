#pragma once
// METEOR in two selectable settings (MeteorOptions::by_name):
//
// "1.5" (default): METEOR 1.5 semantics (Denkowski & Lavie 2014), English defaults
//   alpha 0.85, beta 0.20, gamma 0.60, delta 0.75, module weights exact 1.0 / stem 0.6 /
//   synonym 0.8 / paraphrase 0.6. Modules: exact; Snowball English stems (libstemmer);
//   WordNet 3.0 synonyms (two words match when their morphy base forms share a synset).
//   The alignment is found by an exact branch-and-bound search over all candidate matches:
//   most matched words, then fewest chunks, then the smallest sum of |i - j|, then the
//   highest module weight (long sentences with many repeated words fall back to the best of
//   the bounded exact search and a beam search of width 40, METEOR's own beam size). Function words
//   (kFunctionWords, written for aben) weigh (1 - delta), content words delta, in precision and recall. Per
//   item the best reference wins; the corpus score comes from the summed statistics. The paraphrase module of
//   METEOR 1.5 needs its paraphrase table, which cannot be had here: it is NOT applied
//   (kParaphraseNote), so scores can be slightly lower than METEOR 1.5's jar.
//
// "nltk": NLTK 3.8 nltk.translate.meteor_score.meteor_score: alpha 0.9, beta 3, gamma 0.5,
//   exact, NLTK's PorterStemmer (NLTK_EXTENSIONS) and WordNet synonyms (a candidate stem
//   matches a reference stem found among the lemma names of wordnet.synsets(candidate stem)),
//   equal weights, no function words, its greedy right-to-left matching stage by stage,
//   max over references, mean over items.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "aben/metrics/ngram.hpp"
#include "aben/metrics/types.hpp"
#include "aben/metrics/wordnet.hpp"

namespace aben::metrics {

inline constexpr std::string_view kParaphraseNote =
    "METEOR 1.5 paraphrase module not applied (its paraphrase table is not available)";

// The English function words used by the "1.5" setting (see meteor.cpp for the list).
std::span<const std::string_view> meteor_function_words();

enum class MeteorStemmer { kNone, kSnowballEnglish, kPorterNltk };
enum class MeteorSynonyms { kNone, kSharedSynset, kNltkLemmaNames };
enum class MeteorAlignment { kMinChunks, kNltkGreedy };
enum class MeteorAggregation { kSummedStats, kMeanOfItems };

// Module indices in the per-module statistics.
inline constexpr std::size_t kModuleExact = 0, kModuleStem = 1, kModuleSynonym = 2, kModules = 3;

struct MeteorOptions {
  std::string name = "1.5";
  double alpha = 0.85, beta = 0.20, gamma = 0.60, delta = 0.75;
  std::array<double, kModules> weights = {1.0, 0.6, 0.8};  // exact, stem, synonym
  MeteorStemmer stemmer = MeteorStemmer::kSnowballEnglish;
  MeteorSynonyms synonyms = MeteorSynonyms::kSharedSynset;
  MeteorAlignment alignment = MeteorAlignment::kMinChunks;
  MeteorAggregation aggregation = MeteorAggregation::kSummedStats;
  bool function_words = true;                     // delta weighting of function words
  bool zero_fragmentation_when_identical = true;  // METEOR: no penalty when all words match in one chunk
  // Alignment search (kMinChunks): exact branch and bound up to this many nodes per
  // candidate/reference pair; past it, also a beam search of `beam_width`, and the better wins.
  std::size_t search_node_limit = 20000;
  std::size_t beam_width = 40;
  std::string wordnet_dir = kDefaultWordNetDir;

  static MeteorOptions meteor15();
  static MeteorOptions nltk();
  // "1.5" (also "meteor-1.5", "default") or "nltk"; throws std::invalid_argument otherwise.
  static MeteorOptions by_name(std::string_view name);
};

// Matching statistics of a candidate against one reference (or summed over a corpus).
struct MeteorStats {
  double test_length = 0, ref_length = 0;
  double test_function_words = 0, ref_function_words = 0;
  std::array<double, kModules> test_content{}, test_function{}, ref_content{}, ref_function{};  // matches
  double test_matched = 0, ref_matched = 0;  // matched words
  double chunks = 0;
  MeteorStats& operator+=(const MeteorStats& o);
};

struct MeteorMatch {
  int test = 0, ref = 0;  // token positions
  std::size_t module = kModuleExact;
};

// Score from statistics: F_mean = P R / (alpha P + (1 - alpha) R) with the weighted P and R,
// penalty gamma (chunks / mean matched)^beta, score F_mean (1 - penalty); 0 without matches.
double meteor_from_stats(const MeteorStats& stats, const MeteorOptions& options);

struct MeteorResult {
  double corpus = 0.0;
  MeteorStats stats;  // summed over the items (best reference each)
  std::vector<double> per_item;
  std::vector<int> best_reference;  // index of the reference that gave each item's score
};

class MeteorScorer {
 public:
  // Loads WordNet (shared per folder) and the stemmer; throws on missing resources.
  explicit MeteorScorer(MeteorOptions options);
  ~MeteorScorer();
  MeteorScorer(const MeteorScorer&) = delete;
  MeteorScorer& operator=(const MeteorScorer&) = delete;

  const MeteorOptions& options() const { return options_; }

  // One candidate against its references (tokens).
  double score_item(const std::vector<std::string>& candidate,
                    const std::vector<std::vector<std::string>>& references) const;
  // The alignment and statistics of a candidate against one reference (tokens).
  MeteorStats align(const std::vector<std::string>& candidate, const std::vector<std::string>& reference,
                    std::vector<MeteorMatch>* matches = nullptr) const;

  MeteorResult score(const EncodedCorpus& corpus, int threads = 0, bool show_progress = false) const;
  MeteorResult score(const std::vector<TokenizedItem>& items, int threads = 0) const;

  // Stems as this scorer computes them (for tests and tools).
  std::string stem(std::string_view word) const;

 private:
  struct Lexicon;  // per-vocabulary precomputation (stems, function words, synonyms)
  std::unique_ptr<Lexicon> build_lexicon(const std::vector<std::string>& vocabulary) const;
  MeteorStats align_encoded(const Lexicon& lex, std::span<const std::uint32_t> test,
                            std::span<const std::uint32_t> ref, std::vector<MeteorMatch>* matches) const;
  // NLTK: stage by stage (exact, stem, synonym), each remaining candidate word from the last to
  // the first takes the last remaining reference word that matches it.
  std::vector<MeteorMatch> align_greedy(const Lexicon& lex, std::span<const std::uint32_t> test,
                                        std::span<const std::uint32_t> ref) const;
  // kMinChunks: the best alignment by branch and bound (and beam search where that runs out of nodes).
  std::vector<MeteorMatch> align_exact(const Lexicon& lex, std::span<const std::uint32_t> test,
                                       std::span<const std::uint32_t> ref) const;
  bool synonyms(const Lexicon& lex, std::uint32_t a, std::uint32_t b) const;  // by options.synonyms

  MeteorOptions options_;
  std::shared_ptr<const WordNet> wordnet_;
};

}  // namespace aben::metrics
