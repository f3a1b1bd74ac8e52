#pragma once
// Decoding a split and scoring it: predictions (JSON lines), BLEU-1..4, ROUGE-L, METEOR, CIDEr
// (common/metrics, coco-caption scale), the share of instructions that pass the simulator's
// referential check (common/sim), and whether targets of the same image get different sentences.
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "aben/data/dataset.hpp"
#include "aben/metrics/corpus.hpp"
#include "aben/model/aben.hpp"
#include "aben/model/model_bundle.hpp"
#include "aben/text/sentence_codec.hpp"
#include "aben/train/batching.hpp"

namespace aben::train {

struct Prediction {
  std::size_t sample = 0;           // into Dataset::samples()
  std::string id;                   // sample id
  std::string text;                 // decoded sentence
  model::Generation generation;     // ids, attention maps
  std::optional<bool> referential;  // the referential check (absent without a scene graph)
  std::string referential_reason;
  std::string referential_outcome;  // sim::outcome_name: "unique", "ambiguous", ...
};

struct DecodeRun {
  model::DecodeOptions decode;
  // decode_candidates only: this many more candidates per sample, each drawn from P_g at
  // `sample_temperature` (seeds decode.seed + 1, + 2, ...), appended after the beam's unless
  // their text is already there. More diverse than a beam, for reranking.
  int sampled_candidates = 0;
  double sample_temperature = 1.0;
  int batch_size = 64;
  bool progress = false;
  std::string label = "decode";
};

// Greedy / beam decoding of `samples` (indices into Dataset::samples()) with their features in
// `features` (which must cover `ds`). The batches come from the model's own decode_batch(), as
// in aben-decoder, so x_rel is standardised with the statistics the model was trained with.
std::vector<Prediction> decode_samples(const model::ModelBundle& model, const data::Dataset& ds,
                                       const FeatureTable& features, const std::vector<std::size_t>& samples,
                                       const DecodeRun& run);

struct DistinctStats {
  std::size_t images = 0;           // images with >= 2 decoded targets
  std::size_t images_distinct = 0;  // ... whose targets all got different sentences
  std::size_t pairs = 0;            // pairs of targets of the same image
  std::size_t pairs_distinct = 0;   // ... with different sentences
  double image_share() const { return images ? static_cast<double>(images_distinct) / images : 0.0; }
  double pair_share() const { return pairs ? static_cast<double>(pairs_distinct) / pairs : 0.0; }
};

struct EvaluationReport {
  metrics::CorpusScores scores;
  std::size_t referential_checked = 0, referential_passed = 0;
  std::map<std::string, std::size_t> outcomes;  // checked sentences per sim::outcome_name
  DistinctStats distinct;
  double referential_share() const {
    return referential_checked ? static_cast<double>(referential_passed) / referential_checked : 0.0;
  }
  nlohmann::json to_json() const;
};

// Fills Prediction::referential (for images with a scene graph) and scores the predictions
// against the samples' references.
EvaluationReport evaluate_predictions(const data::Dataset& ds, std::vector<Prediction>& predictions,
                                      const metrics::ScoreOptions& options = {});
// Every finished hypothesis of each sample, best first (Aben::generate_candidates); front() is
// decode_samples()'s prediction.
std::vector<std::vector<Prediction>> decode_candidates(const model::ModelBundle& model,
                                                       const data::Dataset& ds, const FeatureTable& features,
                                                       const std::vector<std::size_t>& samples,
                                                       const DecodeRun& run);

// The oracle reranker, for measuring how much a reranker could gain: each sample's first
// candidate that passes the referential check, else its best one. Needs the scene graphs, so it
// is an evaluation tool only (a robot has no scene graph at decode time).
std::vector<Prediction> pick_first_passing(const data::Dataset& ds,
                                           std::vector<std::vector<Prediction>> candidates);

DistinctStats distinct_sentences(const data::Dataset& ds, const std::vector<Prediction>& predictions);

// One JSON object per line: id, image, split, candidate, references, ended, referential, reason,
// tokens (the subwords).
void write_predictions_jsonl(const std::filesystem::path& path, const data::Dataset& ds,
                             const std::vector<Prediction>& predictions, const text::SentenceCodec& codec);

}  // namespace aben::train
