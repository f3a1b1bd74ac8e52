#include "aben/train/batching.hpp"

#include <stdexcept>

#include "aben/model/neighbourhood.hpp"

namespace aben::train {

void FeatureTable::validate(std::size_t sample_count) const {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("feature table: " + what); };
  if (samples() != sample_count)
    fail("has " + std::to_string(samples()) + " samples, the data set has " + std::to_string(sample_count));
  if (source.cols() != target.cols())
    fail("source has " + std::to_string(source.cols()) + " columns, target " + std::to_string(target.cols()));
  if (scene_index.size() != sample_count)
    fail("scene_index has " + std::to_string(scene_index.size()) + " entries for " +
         std::to_string(sample_count) + " samples");
  if (map.pixels() <= 0 || scene.cols() % map.pixels() != 0)
    fail("scene has " + std::to_string(scene.cols()) + " columns, not a multiple of the map size " +
         std::to_string(map.h) + "x" + std::to_string(map.w));
  const auto images = static_cast<std::size_t>(scene.cols() / map.pixels());
  for (std::size_t i = 0; i < scene_index.size(); ++i)
    if (scene_index[i] >= images)
      fail("scene_index[" + std::to_string(i) + "] = " + std::to_string(scene_index[i]) + " but there are " +
           std::to_string(images) + " scene maps");
}

FeatureStatistics visual_statistics(const model::AbenBatch<float>& b) {
  if (b.size() == 0) throw std::invalid_argument("visual_statistics: an empty batch");
  const nn::Index nb = b.neighbourhood.size() > 0 ? b.neighbourhood.rows() : 0;
  Eigen::MatrixXd rows(b.target.rows() + b.source.rows() + nb, b.size());
  rows.topRows(b.target.rows()) = b.target.cast<double>();
  rows.middleRows(b.target.rows(), b.source.rows()) = b.source.cast<double>();
  if (nb > 0) rows.bottomRows(nb) = b.neighbourhood.cast<double>();
  const Eigen::VectorXd mean = rows.rowwise().mean();
  const Eigen::VectorXd var = (rows.colwise() - mean).array().square().rowwise().mean();
  FeatureStatistics st;
  st.mean = mean.cast<float>();
  st.std = var.cwiseSqrt().cast<float>();
  for (Eigen::Index i = 0; i < st.std.size(); ++i)
    if (!(st.std(i) >= 1e-6f)) st.std(i) = 1.0f;  // a channel that never fires stays centred
  return st;
}

FeatureStatistics feature_statistics(const FeatureTable& f, const std::vector<std::size_t>& samples) {
  if (samples.empty()) throw std::invalid_argument("feature statistics: no samples (empty training split?)");
  const nn::Index dt = f.target.rows(), rows = dt + f.source.rows();
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(rows), sq = Eigen::VectorXd::Zero(rows);
  for (std::size_t i : samples) {
    const auto c = static_cast<nn::Index>(i);
    Eigen::VectorXd x(rows);
    x << f.target.col(c).cast<double>(), f.source.col(c).cast<double>();
    sum += x;
    sq += x.cwiseProduct(x);
  }
  const double n = static_cast<double>(samples.size());
  const Eigen::VectorXd mean = sum / n;
  const Eigen::VectorXd var = (sq / n - mean.cwiseProduct(mean)).cwiseMax(0.0);
  FeatureStatistics st;
  st.mean = mean.cast<float>();
  st.std = var.cwiseSqrt().unaryExpr([](double s) { return s < 1e-6 ? 1.0 : s; }).cast<float>();
  return st;
}

std::vector<std::size_t> split_samples(const data::Dataset& ds, data::Split split) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < ds.samples().size(); ++i)
    if (ds.samples()[i].split == split) out.push_back(i);
  return out;
}

std::vector<Pair> make_pairs(const data::Dataset& ds, data::Split split, const text::SentenceCodec& codec,
                             nn::Index max_length, std::size_t* truncated) {
  std::vector<Pair> pairs;
  std::size_t cut = 0;
  for (std::size_t i : split_samples(ds, split)) {
    const auto& s = ds.samples()[i];
    for (std::size_t r = 0; r < s.references.size(); ++r) {
      Pair p;
      p.sample = i;
      p.reference = static_cast<int>(r);
      p.tokens = codec.encode(s.references[r]);
      if (static_cast<nn::Index>(p.tokens.size()) > max_length) {
        p.tokens.resize(static_cast<std::size_t>(max_length));
        ++cut;
      }
      if (p.tokens.empty()) continue;  // nothing to learn from (cannot happen for valid data)
      pairs.push_back(std::move(p));
    }
  }
  if (truncated) *truncated = cut;
  return pairs;
}

BatchMaker::BatchMaker(const data::Dataset& ds, const FeatureTable& features, bool neighbourhood)
    : ds_(ds), features_(features), neighbourhood_(neighbourhood) {
  features_.validate(ds.samples().size());
  relation_.reserve(ds.samples().size());
  for (const auto& s : ds.samples()) relation_.push_back(ds.standardised_relation_features(s));
}

void BatchMaker::fill(model::AbenBatch<float>& b, nn::Index col, std::size_t sample) const {
  if (sample >= ds_.samples().size())
    throw std::out_of_range("batch: sample index " + std::to_string(sample) + " outside the data set (" +
                            std::to_string(ds_.samples().size()) + " samples)");
  const auto si = static_cast<nn::Index>(sample);
  b.target.col(col) = features_.target.col(si);
  b.source.col(col) = features_.source.col(si);
  const auto& rel = relation_[sample];
  for (int d = 0; d < model::kRelationDim; ++d) b.relation(d, col) = rel[static_cast<std::size_t>(d)];
  const nn::Index px = features_.map.pixels();
  const auto scene =
      features_.scene.middleCols(static_cast<nn::Index>(features_.scene_index[sample]) * px, px);
  b.scene.middleCols(col * px, px) = scene;
  if (neighbourhood_)
    b.neighbourhood.col(col) = model::neighbourhood_features(scene, static_cast<int>(features_.map.h),
                                                             static_cast<int>(features_.map.w),
                                                             ds_.relation_features(ds_.samples()[sample]));
}

model::AbenBatch<float> BatchMaker::samples(std::span<const std::size_t> idx) const {
  model::AbenBatch<float> b;
  const auto n = static_cast<nn::Index>(idx.size());
  b.target.resize(features_.target.rows(), n);
  b.source.resize(features_.source.rows(), n);
  b.relation.resize(model::kRelationDim, n);
  b.scene.resize(features_.scene.rows(), features_.map.pixels() * n);
  if (neighbourhood_) b.neighbourhood.resize(model::kNeighbourhoodCells * features_.scene.rows(), n);
  for (nn::Index c = 0; c < n; ++c) fill(b, c, idx[static_cast<std::size_t>(c)]);
  return b;
}

model::AbenBatch<float> BatchMaker::pairs(const std::vector<Pair>& pairs,
                                          std::span<const std::size_t> order) const {
  std::vector<std::size_t> idx;
  idx.reserve(order.size());
  for (std::size_t o : order) {
    if (o >= pairs.size())
      throw std::out_of_range("batch: pair index " + std::to_string(o) + " outside " +
                              std::to_string(pairs.size()));
    idx.push_back(pairs[o].sample);
  }
  model::AbenBatch<float> b = samples(idx);
  b.tokens.reserve(order.size());
  for (std::size_t o : order) b.tokens.push_back(pairs[o].tokens);
  return b;
}

}  // namespace aben::train
