#pragma once
// Training the listener (common/model/listener.hpp) on the decoder's own candidates, and
// reranking a beam with it.
//
// Examples: each target of a simulated data set is decoded with beam K (decode_candidates); every
// candidate becomes one example, labelled by the referential check on the scene graph. The data
// sets must be other simulator seeds than the decoder's training set, or the decoder's own
// (overfitted) sentences would teach the listener that most sentences pass.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "aben/data/dataset.hpp"
#include "aben/model/listener.hpp"
#include "aben/model/model_bundle.hpp"
#include "aben/train/batching.hpp"
#include "aben/train/evaluate.hpp"

namespace aben::train {

// The listener's input for one sample of a data set with a given sentence.
// It refers to `features`, which must outlive it.
model::ListenerInput listener_input(const data::Dataset& ds, const FeatureTable& features, std::size_t sample,
                                    std::string sentence);

struct ListenerExamples {
  Eigen::MatrixXf scene_parts;           // (scene_dim, examples), unstandardised
  std::vector<std::vector<int>> hashes;  // per example
  std::vector<float> labels;             // 1 = passes the check
  std::vector<double> log_probs;         // the candidate's log P_g
  std::vector<std::size_t> group_begin;  // per target: its first example; group_begin.back() == size
  std::size_t size() const { return labels.size(); }
  std::size_t targets() const { return group_begin.empty() ? 0 : group_begin.size() - 1; }
  void append(const ListenerExamples& other);
};

// Every candidate of every sample with a scene graph, labelled by the check. Throws
// std::invalid_argument when the data set has no scene graphs (nothing to label with).
ListenerExamples listener_examples(const model::ListenerConfig& config, const model::ModelBundle& decoder,
                                   const data::Dataset& ds, const FeatureTable& features,
                                   const DecodeRun& run);

// Shares of targets whose kept candidate passes: the beam's best, the listener's pick, and the
// oracle (any candidate passes).
struct RerankShares {
  double beam_best = 0, listener = 0, oracle = 0;
};
RerankShares rerank_shares(const model::Listener& listener, const ListenerExamples& examples,
                           double log_prob_weight);

struct ListenerTrainOptions {
  int epochs = 30;
  int batch_size = 256;
  double lr = 5e-4;
  double weight_decay = 1e-4;
  std::uint64_t seed = 1;
  std::vector<double> log_prob_weights = {0.0, 0.1, 0.25, 0.5, 1.0};  // tried on validation at the end
  bool progress = false;
};
struct ListenerEpoch {
  int epoch = 0;
  double train_loss = 0, val_loss = 0, val_share = 0;  // val_share: the listener's pick, weight 0
};
struct ListenerTrainReport {
  std::vector<ListenerEpoch> epochs;
  int best_epoch = 0;
  RerankShares val;  // of the kept listener at the chosen weight
  double log_prob_weight = 0;
  nlohmann::json to_json() const;
};
// Trains `listener` (fresh, from its config; sets its scene statistics from `train`), keeps the
// parameters of the epoch with the best validation share and sets config().log_prob_weight to
// the weight that reranks validation best (the smallest on ties).
ListenerTrainReport train_listener(model::Listener& listener, const ListenerExamples& train,
                                   const ListenerExamples& val, const ListenerTrainOptions& options);

// Keeps, for each sample, the candidate the listener picks (model::pick_candidate).
std::vector<Prediction> pick_by_listener(const model::Listener& listener, const data::Dataset& ds,
                                         const FeatureTable& features,
                                         std::vector<std::vector<Prediction>> candidates);

}  // namespace aben::train
