#include "aben/train/listener_training.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "aben/nn/adam.hpp"
#include "aben/nn/rng.hpp"
#include "aben/sim/referential.hpp"
#include "aben/util/progress.hpp"

namespace aben::train {

model::ListenerInput listener_input(const data::Dataset& ds, const FeatureTable& features, std::size_t sample,
                                    std::string sentence) {
  const auto c = static_cast<nn::Index>(sample);
  const nn::Index px = features.map.pixels();
  return {features.target.col(c), features.source.col(c),
          features.scene.middleCols(static_cast<nn::Index>(features.scene_index[sample]) * px, px),
          ds.relation_features(ds.samples()[sample]), std::move(sentence)};
}

void ListenerExamples::append(const ListenerExamples& other) {
  const std::size_t offset = size();
  Eigen::MatrixXf parts(other.scene_parts.rows(), scene_parts.cols() + other.scene_parts.cols());
  if (scene_parts.cols() > 0 && scene_parts.rows() != other.scene_parts.rows())
    throw std::invalid_argument("listener examples: scene parts of different sizes");
  parts << scene_parts, other.scene_parts;
  scene_parts = std::move(parts);
  hashes.insert(hashes.end(), other.hashes.begin(), other.hashes.end());
  labels.insert(labels.end(), other.labels.begin(), other.labels.end());
  log_probs.insert(log_probs.end(), other.log_probs.begin(), other.log_probs.end());
  if (group_begin.empty()) group_begin.push_back(0);
  for (std::size_t g = 1; g < other.group_begin.size(); ++g)
    group_begin.push_back(offset + other.group_begin[g]);
}

ListenerExamples listener_examples(const model::ListenerConfig& config, const model::ModelBundle& decoder,
                                   const data::Dataset& ds, const FeatureTable& features,
                                   const DecodeRun& run) {
  std::vector<std::size_t> samples;
  for (std::size_t i = 0; i < ds.samples().size(); ++i) {
    const auto& s = ds.samples()[i];
    if (ds.image_of(s).scene && s.target_id >= 0) samples.push_back(i);
  }
  if (samples.empty())
    throw std::invalid_argument(
        "listener examples: the data set has no scene graphs to label candidates with");
  const auto candidates = decode_candidates(decoder, ds, features, samples, run);
  const model::Listener shape(config);  // only for scene_part()
  ListenerExamples ex;
  ex.group_begin.push_back(0);
  std::size_t total = 0;
  for (const auto& ranked : candidates) total += ranked.size();
  ex.scene_parts.resize(config.scene_dim(), static_cast<nn::Index>(total));
  for (const auto& ranked : candidates) {
    const std::size_t i = ranked.front().sample;
    const auto& s = ds.samples()[i];
    const Eigen::VectorXf part = shape.scene_part(listener_input(ds, features, i, ""));
    for (const auto& p : ranked) {
      ex.scene_parts.col(static_cast<nn::Index>(ex.size())) = part;
      ex.hashes.push_back(model::sentence_hashes(p.text, config.hash_dim));
      ex.labels.push_back(sim::check_reference(*ds.image_of(s).scene, s.target_id, p.text).passes ? 1.0f
                                                                                                  : 0.0f);
      ex.log_probs.push_back(p.generation.log_prob);
    }
    ex.group_begin.push_back(ex.size());
  }
  return ex;
}

namespace {

std::vector<float> all_logits(const model::Listener& listener, const ListenerExamples& ex) {
  std::vector<float> out;
  out.reserve(ex.size());
  constexpr std::size_t kChunk = 1024;
  for (std::size_t first = 0; first < ex.size(); first += kChunk) {
    const std::size_t n = std::min(kChunk, ex.size() - first);
    const std::vector<std::vector<int>> h(ex.hashes.begin() + static_cast<std::ptrdiff_t>(first),
                                          ex.hashes.begin() + static_cast<std::ptrdiff_t>(first + n));
    const Eigen::MatrixXf z = listener.forward(listener.assemble(
        ex.scene_parts.middleCols(static_cast<nn::Index>(first), static_cast<nn::Index>(n)), h));
    out.insert(out.end(), z.data(), z.data() + z.size());
  }
  return out;
}

RerankShares shares_of(const std::vector<float>& logits, const ListenerExamples& ex, double weight) {
  RerankShares r;
  const std::size_t targets = ex.targets();
  if (targets == 0) return r;
  for (std::size_t g = 0; g < targets; ++g) {
    const std::size_t b = ex.group_begin[g], e = ex.group_begin[g + 1];
    const std::vector<float> z(logits.begin() + static_cast<std::ptrdiff_t>(b),
                               logits.begin() + static_cast<std::ptrdiff_t>(e));
    const std::vector<double> lp(ex.log_probs.begin() + static_cast<std::ptrdiff_t>(b),
                                 ex.log_probs.begin() + static_cast<std::ptrdiff_t>(e));
    r.beam_best += ex.labels[b];
    r.listener += ex.labels[b + model::pick_candidate(z, lp, weight)];
    r.oracle += *std::max_element(ex.labels.begin() + static_cast<std::ptrdiff_t>(b),
                                  ex.labels.begin() + static_cast<std::ptrdiff_t>(e));
  }
  const auto n = static_cast<double>(targets);
  r.beam_best /= n;
  r.listener /= n;
  r.oracle /= n;
  return r;
}

double mean_loss(const std::vector<float>& logits, const std::vector<float>& labels) {
  double total = 0;
  for (std::size_t j = 0; j < logits.size(); ++j) {
    const double z = logits[j];
    total += std::max(z, 0.0) - labels[j] * z + std::log1p(std::exp(-std::abs(z)));
  }
  return logits.empty() ? 0.0 : total / static_cast<double>(logits.size());
}

}  // namespace

RerankShares rerank_shares(const model::Listener& listener, const ListenerExamples& examples,
                           double log_prob_weight) {
  return shares_of(all_logits(listener, examples), examples, log_prob_weight);
}

ListenerTrainReport train_listener(model::Listener& listener, const ListenerExamples& train,
                                   const ListenerExamples& val, const ListenerTrainOptions& options) {
  if (train.size() == 0 || val.targets() == 0)
    throw std::invalid_argument("train_listener: needs training examples and validation targets");
  if (options.epochs < 1 || options.batch_size < 1)
    throw std::invalid_argument("train_listener: epochs and batch size must be at least 1");
  const Eigen::VectorXf mean = train.scene_parts.rowwise().mean();
  const Eigen::VectorXf std =
      ((train.scene_parts.colwise() - mean).array().square().rowwise().mean()).sqrt().matrix();
  listener.set_scene_statistics(mean, std);

  auto& store = listener.store();
  nn::AdamOptions ao;
  ao.lr = options.lr;
  ao.beta1 = 0.9;
  ao.beta2 = 0.999;
  ao.weight_decay = options.weight_decay;
  nn::Adam<float> adam(store, ao);
  nn::Rng rng(options.seed);
  std::vector<std::size_t> order(train.size());
  std::iota(order.begin(), order.end(), std::size_t{0});

  ListenerTrainReport report;
  std::vector<float> best_values(store.values(), store.values() + store.size());
  double best_share = -1;
  std::unique_ptr<ProgressBar> bar;
  if (options.progress) bar = std::make_unique<ProgressBar>("listener", options.epochs);
  for (int epoch = 1; epoch <= options.epochs; ++epoch) {
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    double loss_sum = 0;
    std::size_t batches = 0;
    for (std::size_t first = 0; first < order.size(); first += static_cast<std::size_t>(options.batch_size)) {
      const std::size_t n = std::min(static_cast<std::size_t>(options.batch_size), order.size() - first);
      Eigen::MatrixXf parts(train.scene_parts.rows(), static_cast<nn::Index>(n));
      std::vector<std::vector<int>> h;
      std::vector<float> y;
      for (std::size_t k = 0; k < n; ++k) {
        const std::size_t j = order[first + k];
        parts.col(static_cast<nn::Index>(k)) = train.scene_parts.col(static_cast<nn::Index>(j));
        h.push_back(train.hashes[j]);
        y.push_back(train.labels[j]);
      }
      store.zero_grad();
      loss_sum += listener.loss(listener.assemble(parts, h), y, /*backward=*/true);
      ++batches;
      adam.step();
    }
    const auto val_logits = all_logits(listener, val);
    ListenerEpoch e;
    e.epoch = epoch;
    e.train_loss = loss_sum / static_cast<double>(batches);
    e.val_loss = mean_loss(val_logits, val.labels);
    e.val_share = shares_of(val_logits, val, 0.0).listener;
    report.epochs.push_back(e);
    if (e.val_share > best_share) {
      best_share = e.val_share;
      report.best_epoch = epoch;
      best_values.assign(store.values(), store.values() + store.size());
    }
    if (bar) bar->advance(1);
  }
  std::copy(best_values.begin(), best_values.end(), store.values());
  const auto val_logits = all_logits(listener, val);
  report.val = shares_of(val_logits, val, 0.0);
  report.log_prob_weight = 0.0;
  for (double w : options.log_prob_weights) {
    const auto s = shares_of(val_logits, val, w);
    if (s.listener > report.val.listener) {
      report.val = s;
      report.log_prob_weight = w;
    }
  }
  listener.mutable_config().log_prob_weight = report.log_prob_weight;
  return report;
}

nlohmann::json ListenerTrainReport::to_json() const {
  nlohmann::json e = nlohmann::json::array();
  for (const auto& x : epochs)
    e.push_back({{"epoch", x.epoch},
                 {"train_loss", x.train_loss},
                 {"val_loss", x.val_loss},
                 {"val_share", x.val_share}});
  return {{"epochs", e},
          {"best_epoch", best_epoch},
          {"log_prob_weight", log_prob_weight},
          {"val", {{"beam_best", val.beam_best}, {"listener", val.listener}, {"oracle", val.oracle}}}};
}

std::vector<Prediction> pick_by_listener(const model::Listener& listener, const data::Dataset& ds,
                                         const FeatureTable& features,
                                         std::vector<std::vector<Prediction>> candidates) {
  std::vector<Prediction> out;
  out.reserve(candidates.size());
  for (auto& ranked : candidates) {
    if (ranked.empty()) throw std::invalid_argument("pick_by_listener: a sample has no candidate");
    std::vector<model::ListenerInput> inputs;
    std::vector<double> lp;
    for (const auto& p : ranked) {
      inputs.push_back(listener_input(ds, features, p.sample, p.text));
      lp.push_back(p.generation.log_prob);
    }
    const std::size_t k =
        model::pick_candidate(listener.logits(inputs), lp, listener.config().log_prob_weight);
    out.push_back(std::move(ranked[k]));
  }
  return out;
}

}  // namespace aben::train
