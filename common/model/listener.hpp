#pragma once
// The listener: from what a robot has at decode time (the target and source crop features, the
// scene map, the two boxes' x_rel) and a candidate instruction, the probability that the
// instruction picks out its target and only it. It is trained on the simulator's referential
// check (common/sim/referential.hpp) over the decoder's own candidates, and reranks the beam
// (issue #15, "decoding that checks itself": the Mao et al. 2016 / Luo and Shakhnarovich 2017
// idea of scoring a description by how well it singles out its object).
//
// Input, per candidate: [scene part; sentence part]
//   scene part (standardised with the training examples' mean and std): target feature, source
//     feature, raw x_rel, and the target's neighbourhood on the scene map (neighbourhood.hpp).
//   sentence part: lower-cased words and word bigrams hashed (FNV-1a) into `hash_dim` presence
//     bits, so the listener reads any sentence, not only the decoder's vocabulary.
// Network: Linear -> ReLU -> Linear -> ReLU -> Linear -> one logit.
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aben/model/aben.hpp"
#include "aben/model/relation_features.hpp"
#include "aben/nn/linear.hpp"
#include "aben/nn/params.hpp"

namespace aben::model {

struct ListenerConfig {
  int target_dim = 0, source_dim = 0, map_channels = 0, map_h = 0, map_w = 0;
  int hash_dim = 512;
  int hidden = 128, hidden2 = 128;
  // Rerank score = logit + log_prob_weight * (the candidate's log P_g): 0 trusts the listener
  // alone (beam order breaks ties); chosen on validation by the trainer.
  double log_prob_weight = 0.0;
  int scene_dim() const {
    return target_dim + source_dim + kRelationDim + 6 * map_channels;
  }  // 6: kNeighbourhoodCells
  int input_dim() const { return scene_dim() + hash_dim; }
  nlohmann::json to_json() const;
  static ListenerConfig from_json(const nlohmann::json& j);  // throws std::invalid_argument
  // The feature sizes of a decoder's inputs (the rest as given): what its listener reads.
  static ListenerConfig for_model(const AbenConfig& model, ListenerConfig sizes);
  static ListenerConfig for_model(const AbenConfig& model);
  bool reads_features_of(const AbenConfig& model) const;
  void validate() const;  // throws std::invalid_argument
};

// One candidate to judge. `scene` is (map_channels, map_h * map_w), row-major cells as in the
// feature cache; relation is the raw x_rel of the pair.
struct ListenerInput {
  Eigen::Ref<const Eigen::VectorXf> target;
  Eigen::Ref<const Eigen::VectorXf> source;
  Eigen::Ref<const Eigen::MatrixXf> scene;
  RelationFeatures raw_relation;
  std::string sentence;
};

// The hashed word and bigram bits of a sentence (indices into [0, hash_dim)), sorted, unique.
std::vector<int> sentence_hashes(const std::string& sentence, int hash_dim);

class Listener {
 public:
  explicit Listener(const ListenerConfig& config, std::uint64_t seed = 1);
  ~Listener();
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;

  const ListenerConfig& config() const { return config_; }
  ListenerConfig& mutable_config() { return config_; }
  nn::ParamStore<float>& store() { return store_; }

  // The unstandardised scene part of one input (scene_dim()); throws std::invalid_argument
  // naming the field whose size disagrees with the config.
  Eigen::VectorXf scene_part(const ListenerInput& input) const;
  // Sets the statistics the scene part is standardised with (a std <= 1e-6 is stored as 1).
  void set_scene_statistics(const Eigen::VectorXf& mean, const Eigen::VectorXf& std);
  // (input_dim, B) network input from unstandardised scene parts (scene_dim, B) and hashes.
  Eigen::MatrixXf assemble(const Eigen::MatrixXf& scene_parts,
                           const std::vector<std::vector<int>>& hashes) const;

  // Logits (1, B) of assembled inputs; with `cache`, what backward needs.
  struct Cache {
    nn::Linear<float>::Cache l1, l2, l3;
    Eigen::MatrixXf h1, h2;
  };
  Eigen::MatrixXf forward(const Eigen::MatrixXf& x, Cache* cache = nullptr) const;
  // Binary cross-entropy with logits, mean over the batch; ACCUMULATES parameter gradients when
  // `backward`. labels: 1 = passes the check.
  double loss(const Eigen::MatrixXf& x, const std::vector<float>& labels, bool backward);

  // Logits of a list of inputs (one call, one batch).
  std::vector<float> logits(const std::vector<ListenerInput>& inputs) const;

  void save(const std::filesystem::path& path, const nlohmann::json& extra = {}) const;
  // Throws nn::CheckpointError naming the file when it is not a listener or is damaged.
  static std::unique_ptr<Listener> load(const std::filesystem::path& path);

 private:
  ListenerConfig config_;
  nn::ParamStore<float> store_;
  nn::Param<float> mean_, std_;  // buffers (scene_dim, 1)
  std::unique_ptr<nn::Linear<float>> l1_, l2_, l3_;
};

// The index of the candidate to keep: the best logit + weight * log_prob; the first on ties
// (candidates come best first from the beam). Throws std::invalid_argument on an empty list or
// sizes that disagree.
std::size_t pick_candidate(const std::vector<float>& logits, const std::vector<double>& log_probs,
                           double log_prob_weight);

}  // namespace aben::model
