#include "aben/model/listener.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "aben/model/format_header.hpp"
#include "aben/model/neighbourhood.hpp"
#include "aben/nn/activations.hpp"
#include "aben/nn/checkpoint.hpp"
#include "aben/util/hash.hpp"

namespace aben::model {
namespace {

constexpr const char* kFormat = "aben-listener";
constexpr int kFormatVersion = 1;

std::vector<std::string> lower_words(const std::string& sentence) {
  std::vector<std::string> words;
  std::string w;
  for (char ch : sentence) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) || c == '-' || c == '\'') {
      w.push_back(static_cast<char>(std::tolower(c)));
    } else if (!w.empty()) {
      words.push_back(std::move(w));
      w.clear();
    }
  }
  if (!w.empty()) words.push_back(std::move(w));
  return words;
}

int bucket(std::string_view key, int hash_dim) {
  return static_cast<int>(util::fnv1a64(key) % static_cast<std::uint64_t>(hash_dim));
}

}  // namespace

nlohmann::json ListenerConfig::to_json() const {
  return {{"target_dim", target_dim}, {"source_dim", source_dim}, {"map_channels", map_channels},
          {"map_h", map_h},           {"map_w", map_w},           {"hash_dim", hash_dim},
          {"hidden", hidden},         {"hidden2", hidden2},       {"log_prob_weight", log_prob_weight}};
}

ListenerConfig ListenerConfig::from_json(const nlohmann::json& j) {
  ListenerConfig c;
  try {
    c.target_dim = j.at("target_dim").get<int>();
    c.source_dim = j.at("source_dim").get<int>();
    c.map_channels = j.at("map_channels").get<int>();
    c.map_h = j.at("map_h").get<int>();
    c.map_w = j.at("map_w").get<int>();
    c.hash_dim = j.at("hash_dim").get<int>();
    c.hidden = j.at("hidden").get<int>();
    c.hidden2 = j.at("hidden2").get<int>();
    c.log_prob_weight = j.at("log_prob_weight").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("listener config: ") + e.what());
  }
  c.validate();
  return c;
}

ListenerConfig ListenerConfig::for_model(const AbenConfig& model, ListenerConfig c) {
  c.target_dim = static_cast<int>(model.target_dim);
  c.source_dim = static_cast<int>(model.source_dim);
  c.map_channels = static_cast<int>(model.map_channels);
  c.map_h = static_cast<int>(model.map_h);
  c.map_w = static_cast<int>(model.map_w);
  return c;
}

ListenerConfig ListenerConfig::for_model(const AbenConfig& model) {
  return for_model(model, ListenerConfig{});
}

bool ListenerConfig::reads_features_of(const AbenConfig& m) const {
  return target_dim == m.target_dim && source_dim == m.source_dim && map_channels == m.map_channels &&
         map_h == m.map_h && map_w == m.map_w;
}

void ListenerConfig::validate() const {
  auto positive = [](int v, const char* name) {
    if (v <= 0)
      throw std::invalid_argument(std::string("listener config: ") + name + " must be positive, got " +
                                  std::to_string(v));
  };
  positive(target_dim, "target_dim");
  positive(source_dim, "source_dim");
  positive(map_channels, "map_channels");
  positive(map_h, "map_h");
  positive(map_w, "map_w");
  positive(hash_dim, "hash_dim");
  positive(hidden, "hidden");
  positive(hidden2, "hidden2");
  if (!std::isfinite(log_prob_weight))
    throw std::invalid_argument("listener config: log_prob_weight must be finite");
}

std::vector<int> sentence_hashes(const std::string& sentence, int hash_dim) {
  if (hash_dim <= 0) throw std::invalid_argument("sentence_hashes: hash_dim must be positive");
  const auto words = lower_words(sentence);
  std::vector<int> out;
  for (std::size_t i = 0; i < words.size(); ++i) {
    out.push_back(bucket("w " + words[i], hash_dim));
    if (i + 1 < words.size()) out.push_back(bucket("b " + words[i] + " " + words[i + 1], hash_dim));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Listener::Listener(const ListenerConfig& config, std::uint64_t seed) : config_(config), store_(seed) {
  config_.validate();
  const nn::Index sd = config_.scene_dim();
  mean_ = store_.add_buffer("listener.scene_mean", sd, 1, nn::Init::zeros());
  std_ = store_.add_buffer("listener.scene_std", sd, 1, nn::Init::ones());
  l1_ = std::make_unique<nn::Linear<float>>(store_, "listener.fc1", config_.input_dim(), config_.hidden);
  l2_ = std::make_unique<nn::Linear<float>>(store_, "listener.fc2", config_.hidden, config_.hidden2);
  l3_ = std::make_unique<nn::Linear<float>>(store_, "listener.fc3", config_.hidden2, 1);
}

Listener::~Listener() = default;

Eigen::VectorXf Listener::scene_part(const ListenerInput& in) const {
  const auto& c = config_;
  const nn::Index cells = static_cast<nn::Index>(c.map_h) * c.map_w;
  auto check = [](nn::Index got, nn::Index want, const std::string& what) {
    if (got != want)
      throw std::invalid_argument("listener: " + what + " has " + std::to_string(got) +
                                  ", the listener expects " + std::to_string(want));
  };
  check(in.target.size(), c.target_dim, "the target feature");
  check(in.source.size(), c.source_dim, "the source feature");
  check(in.scene.rows(), c.map_channels, "the scene map's channel count");
  check(in.scene.cols(), cells, "the scene map's cell count");
  for (float v : in.raw_relation)
    if (!std::isfinite(v)) throw std::invalid_argument("listener: x_rel has a non-finite value");
  Eigen::VectorXf out(c.scene_dim());
  nn::Index at = 0;
  out.segment(at, c.target_dim) = in.target;
  at += c.target_dim;
  out.segment(at, c.source_dim) = in.source;
  at += c.source_dim;
  for (int k = 0; k < kRelationDim; ++k) out(at + k) = in.raw_relation[static_cast<std::size_t>(k)];
  at += kRelationDim;
  out.segment(at, kNeighbourhoodCells * c.map_channels) =
      neighbourhood_features(in.scene, c.map_h, c.map_w, in.raw_relation);
  return out;
}

void Listener::set_scene_statistics(const Eigen::VectorXf& mean, const Eigen::VectorXf& std) {
  if (mean.size() != config_.scene_dim() || std.size() != config_.scene_dim())
    throw std::invalid_argument("listener: scene statistics must have " +
                                std::to_string(config_.scene_dim()) + " values");
  mean_.value() = mean;
  std_.value() = std.unaryExpr([](float s) { return s > 1e-6f && std::isfinite(s) ? s : 1.0f; });
}

Eigen::MatrixXf Listener::assemble(const Eigen::MatrixXf& scene_parts,
                                   const std::vector<std::vector<int>>& hashes) const {
  const nn::Index b = scene_parts.cols(), sd = config_.scene_dim();
  if (scene_parts.rows() != sd || static_cast<std::size_t>(b) != hashes.size())
    throw std::invalid_argument("listener: assemble got " + std::to_string(scene_parts.rows()) + " x " +
                                std::to_string(b) + " scene parts and " + std::to_string(hashes.size()) +
                                " sentences");
  Eigen::MatrixXf x = Eigen::MatrixXf::Zero(config_.input_dim(), b);
  const auto mean = mean_.value().col(0);
  const auto sdv = std_.value().col(0);
  x.topRows(sd) = (scene_parts.colwise() - mean).array().colwise() / sdv.array();
  for (nn::Index j = 0; j < b; ++j)
    for (int h : hashes[static_cast<std::size_t>(j)]) {
      if (h < 0 || h >= config_.hash_dim)
        throw std::invalid_argument("listener: a sentence hash is out of range");
      x(sd + h, j) = 1.0f;
    }
  return x;
}

Eigen::MatrixXf Listener::forward(const Eigen::MatrixXf& x, Cache* cache) const {
  if (x.rows() != config_.input_dim())
    throw std::invalid_argument("listener: input has " + std::to_string(x.rows()) + " rows, expected " +
                                std::to_string(config_.input_dim()));
  Eigen::MatrixXf h1 = nn::relu_forward<float>(l1_->forward(x, cache ? &cache->l1 : nullptr));
  Eigen::MatrixXf h2 = nn::relu_forward<float>(l2_->forward(h1, cache ? &cache->l2 : nullptr));
  Eigen::MatrixXf y = l3_->forward(h2, cache ? &cache->l3 : nullptr);
  if (cache) {
    cache->h1 = std::move(h1);
    cache->h2 = std::move(h2);
  }
  return y;
}

double Listener::loss(const Eigen::MatrixXf& x, const std::vector<float>& labels, bool backward) {
  if (static_cast<std::size_t>(x.cols()) != labels.size() || labels.empty())
    throw std::invalid_argument("listener: loss needs one label per input column");
  Cache cache;
  const Eigen::MatrixXf z = forward(x, backward ? &cache : nullptr);
  const auto b = static_cast<double>(labels.size());
  double total = 0;
  Eigen::MatrixXf dz(1, z.cols());
  for (nn::Index j = 0; j < z.cols(); ++j) {
    const double zj = z(0, j), y = labels[static_cast<std::size_t>(j)];
    // log(1 + e^z) - y z, written to stay finite for large |z|.
    total += std::max(zj, 0.0) - y * zj + std::log1p(std::exp(-std::abs(zj)));
    dz(0, j) = static_cast<float>((1.0 / (1.0 + std::exp(-zj)) - y) / b);
  }
  if (backward) {
    const Eigen::MatrixXf dh2 = nn::relu_backward<float>(l3_->backward(dz, cache.l3), cache.h2);
    const Eigen::MatrixXf dh1 = nn::relu_backward<float>(l2_->backward(dh2, cache.l2), cache.h1);
    l1_->backward(dh1, cache.l1);
  }
  return total / b;
}

std::vector<float> Listener::logits(const std::vector<ListenerInput>& inputs) const {
  if (inputs.empty()) return {};
  Eigen::MatrixXf parts(config_.scene_dim(), static_cast<nn::Index>(inputs.size()));
  std::vector<std::vector<int>> hashes;
  hashes.reserve(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    parts.col(static_cast<nn::Index>(i)) = scene_part(inputs[i]);
    hashes.push_back(sentence_hashes(inputs[i].sentence, config_.hash_dim));
  }
  const Eigen::MatrixXf z = forward(assemble(parts, hashes));
  return std::vector<float>(z.data(), z.data() + z.size());
}

void Listener::save(const std::filesystem::path& path, const nlohmann::json& extra) const {
  const nlohmann::json header = {
      {"format", kFormat}, {"version", kFormatVersion}, {"config", config_.to_json()}, {"extra", extra}};
  nn::write_checkpoint(path.string(), nn::checkpoint_from_store(store_, header.dump(), {}), "listener");
}

std::unique_ptr<Listener> Listener::load(const std::filesystem::path& path) {
  const std::string where = "listener file '" + path.string() + "': ";
  const nn::Checkpoint ck = nn::read_checkpoint(path.string(), "listener");
  const nlohmann::json header = read_format_header(ck, where, kFormat, kFormatVersion, "a listener");
  ListenerConfig config;
  try {
    config = ListenerConfig::from_json(header.at("config"));
  } catch (const std::exception& e) {
    throw nn::CheckpointError(where + "bad configuration: " + e.what());
  }
  auto listener = std::make_unique<Listener>(config);
  nn::load_store_from_checkpoint(ck, listener->store_);
  return listener;
}

std::size_t pick_candidate(const std::vector<float>& logits, const std::vector<double>& log_probs,
                           double log_prob_weight) {
  if (logits.empty() || logits.size() != log_probs.size())
    throw std::invalid_argument("pick_candidate: needs one logit and one log-probability per candidate");
  std::size_t best = 0;
  double best_score = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < logits.size(); ++i) {
    const double s = static_cast<double>(logits[i]) + log_prob_weight * log_probs[i];
    if (s > best_score) {
      best_score = s;
      best = i;
    }
  }
  return best;
}

}  // namespace aben::model
