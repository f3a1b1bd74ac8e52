#pragma once
// From a data set, its backbone features and a tokenizer to model::AbenBatch<float>.
//
// Training and the validation loss work on image-sentence PAIRS (one sample x one of its
// references: the paper's 2,295 / 264 / 306); decoding and scoring work on SAMPLES (one target,
// all its references). Both are addressed by indices into these lists.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "aben/data/dataset.hpp"
#include "aben/model/aben.hpp"
#include "aben/nn/tensor.hpp"
#include "aben/text/sentence_codec.hpp"

namespace aben::train {

// The backbone features the trainer needs, for every sample of a data set (index = the sample's
// position in Dataset::samples()). Filled from common/vision's feature cache (features.hpp).
struct FeatureTable {
  std::string backbone_id;
  nn::Mat<float> target;                 // (target_dim, samples) pooled target crop features
  nn::Mat<float> source;                 // (source_dim, samples) pooled source crop features
  nn::Mat<float> scene;                  // (map_channels, map.pixels() * images) one map per image
  nn::Spatial map;                       // (h, w) of one scene map
  std::vector<std::size_t> scene_index;  // (samples) sample -> its image's block in `scene`
  std::size_t samples() const { return static_cast<std::size_t>(target.cols()); }
  // Throws std::invalid_argument naming the field when the shapes disagree or the table does
  // not cover `sample_count` samples.
  void validate(std::size_t sample_count) const;
};

// Per-row mean and standard deviation (population) of [target; source] features over the given
// samples: what AbenConfig::standardise_features divides by. A row whose std is below 1e-6
// (a channel that never fires) gets std 1, so it stays centred and never divides by 0.
// Throws std::invalid_argument on an empty list.
struct FeatureStatistics {
  Eigen::VectorXf mean, std;
};
FeatureStatistics feature_statistics(const FeatureTable& features, const std::vector<std::size_t>& samples);

struct Pair {
  std::size_t sample = 0;   // into Dataset::samples()
  int reference = 0;        // into Sample::references
  std::vector<int> tokens;  // target ids without BOS/EOS, at most max_length
};

// Every (sample, reference) of `split`, in data-set order. References longer than `max_length`
// subwords are cut (counted in `truncated` when given).
std::vector<Pair> make_pairs(const data::Dataset& ds, data::Split split, const text::SentenceCodec& codec,
                             nn::Index max_length, std::size_t* truncated = nullptr);
// Indices (into Dataset::samples()) of the samples of `split`, in data-set order.
std::vector<std::size_t> split_samples(const data::Dataset& ds, data::Split split);

class BatchMaker {
 public:
  // Keeps references: `ds` and `features` must outlive the maker. With `neighbourhood`, the
  // batches carry AbenBatch::neighbourhood (a model with AbenConfig::neighbourhood needs it).
  BatchMaker(const data::Dataset& ds, const FeatureTable& features, bool neighbourhood = false);
  void set_neighbourhood(bool on) { neighbourhood_ = on; }
  // A batch of the given samples, without tokens (for decoding).
  model::AbenBatch<float> samples(std::span<const std::size_t> sample_indices) const;
  // A batch of pairs[order[first .. first+count)] with their tokens (for training / loss).
  model::AbenBatch<float> pairs(const std::vector<Pair>& pairs, std::span<const std::size_t> order) const;

 private:
  void fill(model::AbenBatch<float>& b, nn::Index col, std::size_t sample) const;
  const data::Dataset& ds_;
  const FeatureTable& features_;
  std::vector<model::RelationFeatures> relation_;  // (samples) standardised x_rel
  bool neighbourhood_ = false;
};

// Per-row mean and std (population) of the rows of x_f a model standardises: [target; source;
// neighbourhood] of the batch's columns (the neighbourhood when the batch has one).
FeatureStatistics visual_statistics(const model::AbenBatch<float>& batch);

}  // namespace aben::train
