#pragma once
// score_corpus: every captioning metric of aben on one set of items, with the names
// pycocoevalcap gives them (Bleu_1..Bleu_4, METEOR, ROUGE_L, CIDEr).
//
//   std::vector<aben::metrics::CaptionItem> items = ...;
//   aben::metrics::ScoreOptions opt;            // METEOR 1.5 semantics by default
//   opt.per_item = true;
//   auto scores = aben::metrics::score_corpus(items, opt);
//   scores.bleu[3], scores.meteor, scores.cider, scores.items[i].rouge_l ...
//
// Candidates and references are tokenised with tokenizer.hpp first. Items must have at
// least one reference (std::invalid_argument naming the item otherwise); an empty
// candidate scores 0 on every metric.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "aben/metrics/bleu.hpp"
#include "aben/metrics/meteor.hpp"
#include "aben/metrics/types.hpp"

namespace aben::metrics {

// pycocoevalcap's metric names, in its print order.
inline constexpr std::array<std::string_view, 7> kMetricNames = {"Bleu_1", "Bleu_2",  "Bleu_3", "Bleu_4",
                                                                 "METEOR", "ROUGE_L", "CIDEr"};

struct ItemScores {
  std::string id;
  std::array<double, 4> bleu{};
  double meteor = 0.0;
  double rouge_l = 0.0;
  double cider = 0.0;
  // The simulator's referential check (referential_success.hpp): 1 when the candidate
  // picks out the target and only it, 0 otherwise; absent for an item without a scene.
  std::optional<double> referential_success;
  std::string referential_reason;  // check_reference's reason ("unique", "ambiguous: 3 candidates", ...)

  // The value of `metric` (one of kMetricNames); throws std::invalid_argument on another name.
  double get(std::string_view metric) const;
};

// Wall seconds of score_corpus's phases (METEOR includes loading WordNet and its lexicon).
struct ScoreTimings {
  double tokenize = 0, bleu = 0, rouge = 0, cider = 0, meteor = 0;
};

struct CorpusScores {
  std::size_t n_items = 0;
  std::array<double, 4> bleu{};  // Bleu_1..Bleu_4
  double meteor = 0.0;
  double rouge_l = 0.0;
  double cider = 0.0;
  // Share of the scored items (those with a scene) whose candidate passes the referential
  // check; absent when no item was checked. Output name "Referential_success".
  std::optional<double> referential_success;
  std::size_t referential_scored = 0;  // items checked (the share's denominator)
  std::size_t referential_passed = 0;
  BleuStats bleu_stats;
  MeteorStats meteor_stats;       // summed statistics (meaningful for the 1.5 variant)
  std::string meteor_variant;     // MeteorOptions::name
  std::vector<ItemScores> items;  // filled when ScoreOptions::per_item
  ScoreTimings timings;

  // Value by pycocoevalcap name ("Bleu_1", ..., "CIDEr"); throws std::invalid_argument otherwise.
  double get(std::string_view metric) const;
};

struct ScoreOptions {
  bool per_item = false;
  bool compute_meteor = true;
  MeteorOptions meteor = MeteorOptions::meteor15();
  int threads = 0;             // 0: one per hardware thread
  bool show_progress = false;  // progress bar on stderr for the METEOR stage
};

CorpusScores score_corpus(const std::vector<CaptionItem>& items, const ScoreOptions& options = {});

}  // namespace aben::metrics
