#include "aben/metrics/meteor.hpp"

#include <libstemmer.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <unordered_map>

#include "aben/metrics/porter_stemmer.hpp"
#include "aben/util/parallel.hpp"
#include "aben/util/progress.hpp"

namespace aben::metrics {
namespace {

// English function words for the "1.5" setting: closed-class words of high frequency
// (articles, auxiliaries and modals, pronouns, conjunctions, the most frequent
// prepositions and particles). METEOR 1.5 ships its own frequency-derived list; this one
// is written for aben, keeping spatial words that carry meaning in fetching instructions
// (near, next, behind, left, right, top, ...) as content words. Sorted.
constexpr std::string_view kFunctionWords[] = {
    "a",       "about",  "after",   "again",  "all",     "also",    "am",      "an",         "and",
    "any",     "are",    "as",      "at",     "be",      "because", "been",    "before",     "being",
    "both",    "but",    "by",      "can",    "could",   "did",     "do",      "does",       "doing",
    "done",    "during", "each",    "either", "else",    "every",   "for",     "from",       "had",
    "has",     "have",   "having",  "he",     "her",     "here",    "hers",    "herself",    "him",
    "himself", "his",    "how",     "i",      "if",      "in",      "into",    "is",         "it",
    "its",     "itself", "just",    "may",    "me",      "might",   "mine",    "more",       "most",
    "much",    "must",   "my",      "myself", "neither", "no",      "nor",     "not",        "of",
    "off",     "on",     "once",    "only",   "or",      "other",   "our",     "ours",       "ourselves",
    "out",     "over",   "own",     "same",   "shall",   "she",     "should",  "so",         "some",
    "such",    "than",   "that",    "the",    "their",   "theirs",  "them",    "themselves", "then",
    "there",   "these",  "they",    "this",   "those",   "though",  "through", "thus",       "to",
    "too",     "until",  "up",      "us",     "very",    "was",     "we",      "were",       "what",
    "when",    "where",  "whether", "which",  "while",   "who",     "whom",    "whose",      "why",
    "will",    "with",   "would",   "yet",    "you",     "your",    "yours",   "yourself",   "yourselves",
};

bool is_function_word(std::string_view w) {
  return std::binary_search(std::begin(kFunctionWords), std::end(kFunctionWords), w);
}

// libstemmer's Snowball English stemmer; one instance, serialised (it is not re-entrant).
class SnowballEnglish {
 public:
  SnowballEnglish() : stemmer_(sb_stemmer_new("english", "UTF_8")) {
    if (!stemmer_) throw std::runtime_error("METEOR: libstemmer has no 'english' stemmer");
  }
  ~SnowballEnglish() { sb_stemmer_delete(stemmer_); }
  SnowballEnglish(const SnowballEnglish&) = delete;
  SnowballEnglish& operator=(const SnowballEnglish&) = delete;
  std::string stem(std::string_view w) {
    std::lock_guard lock(mutex_);
    const sb_symbol* out =
        sb_stemmer_stem(stemmer_, reinterpret_cast<const sb_symbol*>(w.data()), static_cast<int>(w.size()));
    if (!out)
      throw std::runtime_error("METEOR: libstemmer ran out of memory stemming '" + std::string(w) + "'");
    return std::string(reinterpret_cast<const char*>(out),
                       static_cast<std::size_t>(sb_stemmer_length(stemmer_)));
  }

 private:
  sb_stemmer* stemmer_;
  std::mutex mutex_;
};

SnowballEnglish& snowball() {
  static SnowballEnglish s;
  return s;
}

bool sorted_intersect(const std::vector<WordNet::SynsetId>& a, const std::vector<WordNet::SynsetId>& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i] == b[j]) return true;
    if (a[i] < b[j])
      ++i;
    else
      ++j;
  }
  return false;
}

}  // namespace

std::span<const std::string_view> meteor_function_words() { return kFunctionWords; }

MeteorOptions MeteorOptions::meteor15() { return MeteorOptions{}; }

MeteorOptions MeteorOptions::nltk() {
  MeteorOptions o;
  o.name = "nltk";
  o.alpha = 0.9;
  o.beta = 3.0;
  o.gamma = 0.5;
  o.delta = 1.0;
  o.weights = {1.0, 1.0, 1.0};
  o.stemmer = MeteorStemmer::kPorterNltk;
  o.synonyms = MeteorSynonyms::kNltkLemmaNames;
  o.alignment = MeteorAlignment::kNltkGreedy;
  o.aggregation = MeteorAggregation::kMeanOfItems;
  o.function_words = false;
  o.zero_fragmentation_when_identical = false;
  return o;
}

MeteorOptions MeteorOptions::by_name(std::string_view name) {
  if (name == "1.5" || name == "meteor-1.5" || name == "default") return meteor15();
  if (name == "nltk") return nltk();
  throw std::invalid_argument("METEOR: unknown setting '" + std::string(name) +
                              "' (expected '1.5' or 'nltk')");
}

MeteorStats& MeteorStats::operator+=(const MeteorStats& o) {
  test_length += o.test_length;
  ref_length += o.ref_length;
  test_function_words += o.test_function_words;
  ref_function_words += o.ref_function_words;
  for (std::size_t m = 0; m < kModules; ++m) {
    test_content[m] += o.test_content[m];
    test_function[m] += o.test_function[m];
    ref_content[m] += o.ref_content[m];
    ref_function[m] += o.ref_function[m];
  }
  test_matched += o.test_matched;
  ref_matched += o.ref_matched;
  chunks += o.chunks;
  return *this;
}

double meteor_from_stats(const MeteorStats& s, const MeteorOptions& o) {
  if (s.test_length <= 0 || s.ref_length <= 0 || s.test_matched <= 0 || s.ref_matched <= 0) return 0.0;
  double test_weighted = 0, ref_weighted = 0, test_len, ref_len;
  if (o.function_words) {
    for (std::size_t m = 0; m < kModules; ++m) {
      test_weighted += o.weights[m] * (o.delta * s.test_content[m] + (1 - o.delta) * s.test_function[m]);
      ref_weighted += o.weights[m] * (o.delta * s.ref_content[m] + (1 - o.delta) * s.ref_function[m]);
    }
    test_len = o.delta * (s.test_length - s.test_function_words) + (1 - o.delta) * s.test_function_words;
    ref_len = o.delta * (s.ref_length - s.ref_function_words) + (1 - o.delta) * s.ref_function_words;
  } else {
    for (std::size_t m = 0; m < kModules; ++m) {
      test_weighted += o.weights[m] * (s.test_content[m] + s.test_function[m]);
      ref_weighted += o.weights[m] * (s.ref_content[m] + s.ref_function[m]);
    }
    test_len = s.test_length;
    ref_len = s.ref_length;
  }
  if (test_len <= 0 || ref_len <= 0) return 0.0;
  const double precision = test_weighted / test_len;
  const double recall = ref_weighted / ref_len;
  if (precision <= 0 || recall <= 0) return 0.0;
  const double fmean = (precision * recall) / (o.alpha * precision + (1 - o.alpha) * recall);
  double frag;
  if (o.zero_fragmentation_when_identical && s.test_matched == s.test_length &&
      s.ref_matched == s.ref_length && s.chunks == 1)
    frag = 0.0;
  else
    frag = s.chunks / ((s.test_matched + s.ref_matched) / 2);
  const double penalty = o.gamma * std::pow(frag, o.beta);
  return (1 - penalty) * fmean;
}

// ---------------------------------------------------------------------------------------
struct MeteorScorer::Lexicon {
  std::vector<std::uint32_t> stem;                      // token id -> stem id
  std::vector<char> function;                           // token id -> function word?
  std::vector<std::vector<WordNet::SynsetId>> synsets;  // kSharedSynset: token id -> sorted synsets
  std::vector<std::vector<std::uint32_t>> names;        // kNltkLemmaNames: token id -> sorted stem ids
};

MeteorScorer::MeteorScorer(MeteorOptions options) : options_(std::move(options)) {
  if (!(options_.alpha > 0 && options_.alpha <= 1) || options_.beta < 0 || options_.gamma < 0 ||
      options_.gamma > 1 || options_.delta < 0 || options_.delta > 1)
    throw std::invalid_argument(
        "METEOR '" + options_.name +
        "': parameters out of range (need 0 < alpha <= 1, beta >= 0, 0 <= gamma <= 1, "
        "0 <= delta <= 1)");
  if (options_.synonyms != MeteorSynonyms::kNone) wordnet_ = WordNet::shared(options_.wordnet_dir);
  if (options_.stemmer == MeteorStemmer::kSnowballEnglish) (void)snowball();
}

MeteorScorer::~MeteorScorer() = default;

std::string MeteorScorer::stem(std::string_view word) const {
  switch (options_.stemmer) {
    case MeteorStemmer::kSnowballEnglish:
      return snowball().stem(word);
    case MeteorStemmer::kPorterNltk:
      return porter_stem_nltk(word);
    case MeteorStemmer::kNone:
      break;
  }
  return std::string(word);
}

std::unique_ptr<MeteorScorer::Lexicon> MeteorScorer::build_lexicon(
    const std::vector<std::string>& vocab) const {
  auto lex = std::make_unique<Lexicon>();
  const std::size_t v = vocab.size();
  std::unordered_map<std::string, std::uint32_t> stem_ids;
  std::vector<std::string> stems;
  lex->stem.resize(v);
  lex->function.resize(v);
  for (std::size_t t = 0; t < v; ++t) {
    std::string s = stem(vocab[t]);
    auto [it, inserted] = stem_ids.try_emplace(s, static_cast<std::uint32_t>(stems.size()));
    if (inserted) stems.push_back(std::move(s));
    lex->stem[t] = it->second;
    lex->function[t] = options_.function_words && is_function_word(vocab[t]);
  }
  if (options_.synonyms == MeteorSynonyms::kSharedSynset) {
    lex->synsets.resize(v);
    for (std::size_t t = 0; t < v; ++t) {
      auto ids = wordnet_->synsets(vocab[t]);
      std::sort(ids.begin(), ids.end());
      ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
      lex->synsets[t] = std::move(ids);
    }
  } else if (options_.synonyms == MeteorSynonyms::kNltkLemmaNames) {
    // NLTK looks synonyms up on the *stemmed* candidate word and compares reference stems
    // with the lemma names; a name that is no stem of this vocabulary can never match.
    std::vector<std::vector<std::uint32_t>> by_stem(stems.size());
    for (std::size_t s = 0; s < stems.size(); ++s) {
      auto& out = by_stem[s];
      out.push_back(static_cast<std::uint32_t>(s));
      for (auto id : wordnet_->synsets(stems[s])) {
        for (const auto& name : wordnet_->lemma_names(id)) {
          if (name.find('_') != std::string::npos) continue;
          if (auto it = stem_ids.find(name); it != stem_ids.end()) out.push_back(it->second);
        }
      }
      std::sort(out.begin(), out.end());
      out.erase(std::unique(out.begin(), out.end()), out.end());
    }
    lex->names.resize(v);
    for (std::size_t t = 0; t < v; ++t) lex->names[t] = by_stem[lex->stem[t]];
  }
  return lex;
}

namespace {

using Edges = std::vector<std::vector<MeteorMatch>>;  // per test position, candidate matches

// The alignment objective, best first: most matches, fewest chunks, smallest sum of
// |test - ref| distances, highest module weight.
struct Objective {
  int count = -1, chunks = 0;
  long dist = 0;
  double weight = 0;
  bool better_than(const Objective& o) const {
    if (count != o.count) return count > o.count;
    if (chunks != o.chunks) return chunks < o.chunks;
    if (dist != o.dist) return dist < o.dist;
    return weight > o.weight + 1e-12;
  }
};

struct SearchState {
  const Edges* edges;
  const std::array<double, kModules>* weights;
  std::vector<char> used;                     // per reference position
  std::vector<int> free_edges;                // per test position: edges to unused reference positions
  std::vector<std::vector<int>> ref_to_test;  // per reference position: test positions with an edge to it
  std::vector<int> matched_ref;               // per test position, -1 if unmatched
  std::vector<MeteorMatch> current;
  std::size_t nodes = 0, node_limit = 0;
  bool exhausted = false;  // the node limit stopped the search
  Objective best;
  std::vector<MeteorMatch> best_matches;

  void take(int ref, bool on) {
    used[static_cast<std::size_t>(ref)] = on ? 1 : 0;
    for (int t : ref_to_test[static_cast<std::size_t>(ref)])
      free_edges[static_cast<std::size_t>(t)] += on ? -1 : 1;
  }
};

// Exact branch and bound over the test positions in order.
void search(SearchState& s, int i, const Objective& cur) {
  const auto& edges = *s.edges;
  const int n = static_cast<int>(edges.size());
  if (++s.nodes > s.node_limit && s.best.count >= 0) {
    s.exhausted = true;
    return;
  }
  int possible = 0;  // test positions from i on that can still be matched
  for (int k = i; k < n; ++k) possible += s.free_edges[static_cast<std::size_t>(k)] > 0 ? 1 : 0;
  const int ub = cur.count + possible;
  if (ub < s.best.count) return;
  if (ub == s.best.count) {
    if (cur.chunks > s.best.chunks) return;
    if (cur.chunks == s.best.chunks && cur.dist > s.best.dist) return;
  }
  if (i == n || possible == 0) {
    if (cur.better_than(s.best)) {
      s.best = cur;
      s.best_matches = s.current;
    }
    return;
  }
  const auto ui = static_cast<std::size_t>(i);
  const int prev = i > 0 ? s.matched_ref[ui - 1] : -1;
  // Candidates in a promising order: continue the chunk first, then by module and distance.
  std::vector<const MeteorMatch*> order;
  for (const auto& e : edges[ui])
    if (!s.used[static_cast<std::size_t>(e.ref)]) order.push_back(&e);
  std::sort(order.begin(), order.end(), [&](const MeteorMatch* a, const MeteorMatch* b) {
    const bool ca = prev >= 0 && a->ref == prev + 1, cb = prev >= 0 && b->ref == prev + 1;
    if (ca != cb) return ca;
    if (a->module != b->module) return a->module < b->module;
    return std::abs(a->ref - i) < std::abs(b->ref - i);
  });
  for (const MeteorMatch* e : order) {
    const bool continues = prev >= 0 && e->ref == prev + 1;
    s.take(e->ref, true);
    s.matched_ref[ui] = e->ref;
    s.current.push_back(*e);
    search(s, i + 1,
           {cur.count + 1, cur.chunks + (continues ? 0 : 1), cur.dist + std::abs(e->ref - i),
            cur.weight + (*s.weights)[e->module]});
    s.current.pop_back();
    s.matched_ref[ui] = -1;
    s.take(e->ref, false);
  }
  search(s, i + 1, cur);
}

// Beam search over the test positions in order (for pairs where the exact search ran
// out of nodes): keeps the `width` best partial alignments by the same objective.
std::vector<MeteorMatch> beam_search(const Edges& edges, int m, const std::array<double, kModules>& weights,
                                     std::size_t width, Objective* result) {
  struct Partial {
    Objective obj{0, 0, 0, 0.0};
    std::vector<char> used;
    int last_ref = -1;  // reference position matched at the previous test position, -1 if none
    int potential = 0;
    std::vector<MeteorMatch> matches;
  };
  std::vector<Partial> beam(1);
  beam[0].used.assign(static_cast<std::size_t>(m), 0);
  const int n = static_cast<int>(edges.size());
  for (int i = 0; i < n; ++i) {
    std::vector<Partial> next;
    for (const auto& p : beam) {
      Partial skip = p;
      skip.last_ref = -1;
      next.push_back(std::move(skip));
      for (const auto& e : edges[static_cast<std::size_t>(i)]) {
        if (p.used[static_cast<std::size_t>(e.ref)]) continue;
        Partial q = p;
        const bool continues = p.last_ref >= 0 && e.ref == p.last_ref + 1;
        q.obj = {p.obj.count + 1, p.obj.chunks + (continues ? 0 : 1), p.obj.dist + std::abs(e.ref - i),
                 p.obj.weight + weights[e.module]};
        q.used[static_cast<std::size_t>(e.ref)] = 1;
        q.last_ref = e.ref;
        q.matches.push_back(e);
        next.push_back(std::move(q));
      }
    }
    // Rank by what each partial alignment can still reach: its matches plus the later test
    // positions that still have a free candidate, then chunks, distance, weight.
    for (auto& p : next) {
      int possible = 0;
      for (int k = i + 1; k < n; ++k) {
        for (const auto& e : edges[static_cast<std::size_t>(k)]) {
          if (!p.used[static_cast<std::size_t>(e.ref)]) {
            ++possible;
            break;
          }
        }
      }
      p.potential = p.obj.count + possible;
    }
    std::stable_sort(next.begin(), next.end(), [](const Partial& a, const Partial& b) {
      if (a.potential != b.potential) return a.potential > b.potential;
      return a.obj.better_than(b.obj);
    });
    // Drop duplicates (same used set and chunk state), keeping the best.
    std::vector<Partial> kept;
    for (auto& p : next) {
      bool dup = false;
      for (const auto& k : kept) dup = dup || (k.last_ref == p.last_ref && k.used == p.used);
      if (!dup) kept.push_back(std::move(p));
      if (kept.size() >= width) break;
    }
    beam = std::move(kept);
  }
  std::size_t best = 0;
  for (std::size_t k = 1; k < beam.size(); ++k)
    if (beam[k].obj.better_than(beam[best].obj)) best = k;
  *result = beam[best].obj;
  return beam[best].matches;
}

}  // namespace

namespace {

// Lengths, function-word counts, matches per module and chunks of an alignment; `matches` are
// sorted by test position.
MeteorStats alignment_stats(const std::vector<char>& function_word, std::span<const std::uint32_t> test,
                            std::span<const std::uint32_t> ref, const std::vector<MeteorMatch>& matches) {
  MeteorStats st;
  st.test_length = static_cast<int>(test.size());
  st.ref_length = static_cast<int>(ref.size());
  for (auto t : test) st.test_function_words += function_word[t] ? 1 : 0;
  for (auto r : ref) st.ref_function_words += function_word[r] ? 1 : 0;
  for (const auto& mt : matches) {
    const auto t = test[static_cast<std::size_t>(mt.test)], r = ref[static_cast<std::size_t>(mt.ref)];
    (function_word[t] ? st.test_function : st.test_content)[mt.module] += 1;
    (function_word[r] ? st.ref_function : st.ref_content)[mt.module] += 1;
  }
  st.test_matched = st.ref_matched = static_cast<double>(matches.size());
  if (!matches.empty()) {
    int chunks = 1;
    for (std::size_t k = 0; k + 1 < matches.size(); ++k)
      if (!(matches[k + 1].test == matches[k].test + 1 && matches[k + 1].ref == matches[k].ref + 1)) ++chunks;
    st.chunks = chunks;
  }
  return st;
}

}  // namespace

bool MeteorScorer::synonyms(const Lexicon& lex, std::uint32_t a, std::uint32_t b) const {
  switch (options_.synonyms) {
    case MeteorSynonyms::kSharedSynset:
      return sorted_intersect(lex.synsets[a], lex.synsets[b]);
    case MeteorSynonyms::kNltkLemmaNames:
      return std::binary_search(lex.names[a].begin(), lex.names[a].end(), lex.stem[b]);
    case MeteorSynonyms::kNone:
      break;
  }
  return false;
}

std::vector<MeteorMatch> MeteorScorer::align_greedy(const Lexicon& lex, std::span<const std::uint32_t> test,
                                                    std::span<const std::uint32_t> ref) const {
  const int n = static_cast<int>(test.size()), m = static_cast<int>(ref.size());
  std::vector<MeteorMatch> matches;
  std::vector<int> test_left(static_cast<std::size_t>(n)), ref_left(static_cast<std::size_t>(m));
  for (int i = 0; i < n; ++i) test_left[static_cast<std::size_t>(i)] = i;
  for (int j = 0; j < m; ++j) ref_left[static_cast<std::size_t>(j)] = j;
  auto stage = [&](std::size_t module, auto&& pred) {
    for (std::size_t ii = test_left.size(); ii-- > 0;) {
      const int i = test_left[ii];
      for (std::size_t jj = ref_left.size(); jj-- > 0;) {
        const int j = ref_left[jj];
        if (pred(test[static_cast<std::size_t>(i)], ref[static_cast<std::size_t>(j)])) {
          matches.push_back({i, j, module});
          test_left.erase(test_left.begin() + static_cast<std::ptrdiff_t>(ii));
          ref_left.erase(ref_left.begin() + static_cast<std::ptrdiff_t>(jj));
          break;
        }
      }
    }
  };
  stage(kModuleExact, [](std::uint32_t a, std::uint32_t b) { return a == b; });
  if (options_.stemmer != MeteorStemmer::kNone)
    stage(kModuleStem, [&](std::uint32_t a, std::uint32_t b) { return lex.stem[a] == lex.stem[b]; });
  if (options_.synonyms != MeteorSynonyms::kNone)
    stage(kModuleSynonym, [&](std::uint32_t a, std::uint32_t b) { return synonyms(lex, a, b); });
  return matches;
}

std::vector<MeteorMatch> MeteorScorer::align_exact(const Lexicon& lex, std::span<const std::uint32_t> test,
                                                   std::span<const std::uint32_t> ref) const {
  const int n = static_cast<int>(test.size()), m = static_cast<int>(ref.size());
  const bool use_stem = options_.stemmer != MeteorStemmer::kNone;
  // Every (test, reference) pair that some module matches, by the first module that does.
  Edges edges(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto a = test[static_cast<std::size_t>(i)];
    for (int j = 0; j < m; ++j) {
      const auto b = ref[static_cast<std::size_t>(j)];
      if (a == b)
        edges[static_cast<std::size_t>(i)].push_back({i, j, kModuleExact});
      else if (use_stem && lex.stem[a] == lex.stem[b])
        edges[static_cast<std::size_t>(i)].push_back({i, j, kModuleStem});
      else if (synonyms(lex, a, b))
        edges[static_cast<std::size_t>(i)].push_back({i, j, kModuleSynonym});
    }
  }
  SearchState s;
  s.edges = &edges;
  s.weights = &options_.weights;
  s.used.assign(static_cast<std::size_t>(m), 0);
  s.free_edges.assign(static_cast<std::size_t>(n), 0);
  s.ref_to_test.resize(static_cast<std::size_t>(m));
  for (int i = 0; i < n; ++i) {
    for (const auto& e : edges[static_cast<std::size_t>(i)]) {
      ++s.free_edges[static_cast<std::size_t>(i)];
      s.ref_to_test[static_cast<std::size_t>(e.ref)].push_back(i);
    }
  }
  s.matched_ref.assign(static_cast<std::size_t>(n), -1);
  s.node_limit = options_.search_node_limit;
  search(s, 0, Objective{0, 0, 0, 0.0});
  std::vector<MeteorMatch> matches = std::move(s.best_matches);
  if (s.exhausted) {
    Objective beam_obj;
    auto beam = beam_search(edges, m, options_.weights, options_.beam_width, &beam_obj);
    if (beam_obj.better_than(s.best)) matches = std::move(beam);
  }
  return matches;
}

MeteorStats MeteorScorer::align_encoded(const Lexicon& lex, std::span<const std::uint32_t> test,
                                        std::span<const std::uint32_t> ref,
                                        std::vector<MeteorMatch>* matches_out) const {
  std::vector<MeteorMatch> matches;
  if (!test.empty() && !ref.empty())
    matches = options_.alignment == MeteorAlignment::kNltkGreedy ? align_greedy(lex, test, ref)
                                                                 : align_exact(lex, test, ref);
  std::sort(matches.begin(), matches.end(),
            [](const MeteorMatch& a, const MeteorMatch& b) { return a.test < b.test; });
  MeteorStats st = alignment_stats(lex.function, test, ref, matches);
  if (matches_out) *matches_out = std::move(matches);
  return st;
}

MeteorResult MeteorScorer::score(const EncodedCorpus& corpus, int threads, bool show_progress) const {
  const auto lex = build_lexicon(corpus.vocabulary);
  const std::size_t n = corpus.candidates.size();
  MeteorResult r;
  r.per_item.assign(n, 0.0);
  r.best_reference.assign(n, 0);
  std::vector<MeteorStats> best_stats(n);
  std::unique_ptr<ProgressBar> bar;
  if (show_progress)
    bar = std::make_unique<ProgressBar>("METEOR " + options_.name, static_cast<std::int64_t>(n));
  util::parallel_for(
      n, threads,
      [&](std::size_t i) {
        double best = -1.0;
        const auto& refs = corpus.references[i];
        for (std::size_t k = 0; k < refs.size(); ++k) {
          const MeteorStats st = align_encoded(*lex, corpus.candidates[i], refs[k], nullptr);
          const double sc = meteor_from_stats(st, options_);
          if (sc > best) {
            best = sc;
            best_stats[i] = st;
            r.best_reference[i] = static_cast<int>(k);
          }
        }
        r.per_item[i] = std::max(best, 0.0);
      },
      [&](std::size_t done) {
        if (bar) bar->advance(static_cast<std::int64_t>(done));
      });
  if (bar) bar->finish();
  for (const auto& st : best_stats) r.stats += st;
  if (options_.aggregation == MeteorAggregation::kSummedStats) {
    r.corpus = meteor_from_stats(r.stats, options_);
  } else {
    double sum = 0.0;
    for (double v : r.per_item) sum += v;
    r.corpus = n ? sum / static_cast<double>(n) : 0.0;
  }
  return r;
}

MeteorResult MeteorScorer::score(const std::vector<TokenizedItem>& items, int threads) const {
  return score(encode_corpus(items), threads, false);
}

double MeteorScorer::score_item(const std::vector<std::string>& candidate,
                                const std::vector<std::vector<std::string>>& references) const {
  return score(std::vector<TokenizedItem>{{candidate, references}}, 1).per_item.at(0);
}

MeteorStats MeteorScorer::align(const std::vector<std::string>& candidate,
                                const std::vector<std::string>& reference,
                                std::vector<MeteorMatch>* matches) const {
  const EncodedCorpus corpus = encode_corpus({TokenizedItem{candidate, {reference}}});
  const auto lex = build_lexicon(corpus.vocabulary);
  return align_encoded(*lex, corpus.candidates[0], corpus.references[0][0], matches);
}

}  // namespace aben::metrics
