#include "aben/model/aben.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "aben/model/aben_impl.hpp"

namespace aben::model {

template <typename T>
Aben<T>::Aben(const AbenConfig& config, nn::ParamStore<T>& store)
    : impl_(std::make_unique<Impl>(config, store)) {}
template <typename T>
Aben<T>::~Aben() = default;
template <typename T>
const AbenConfig& Aben<T>::config() const {
  return impl_->config;
}
template <typename T>
nn::ParamStore<T>& Aben<T>::store() {
  return impl_->store;
}

template <typename T>
Losses Aben<T>::forward_backward(const AbenBatch<T>& batch, const TrainStepOptions& options, nn::Rng& rng) {
  impl_->bf16_stale = impl_->precision == DecodePrecision::kBf16;  // the weights are about to change
  return impl_->run(batch, options, rng, /*backward=*/true);
}

template <typename T>
Losses Aben<T>::evaluate(const AbenBatch<T>& batch) const {
  nn::Rng rng(0);
  TrainStepOptions eval_options;
  eval_options.training = false;  // running BatchNorm statistics, no dropout
  return impl_->run(batch, eval_options, rng, /*backward=*/false);
}

template <typename T>
Losses Aben<T>::loss(const AbenBatch<T>& batch, const TrainStepOptions& options, nn::Rng& rng) const {
  const auto saved = impl_->save_running_stats();
  Losses l = impl_->run(batch, options, rng, /*backward=*/false);
  impl_->restore_running_stats(saved);
  return l;
}

template <typename T>
std::vector<Generation> Aben<T>::generate(const AbenBatch<T>& batch, const DecodeOptions& options) const {
  auto candidates = impl_->generate_candidates(batch, options, /*every=*/false);
  std::vector<Generation> best;
  best.reserve(candidates.size());
  for (auto& c : candidates) best.push_back(std::move(c.front()));
  return best;
}

template <typename T>
std::vector<std::vector<Generation>> Aben<T>::generate_candidates(const AbenBatch<T>& batch,
                                                                  const DecodeOptions& options) const {
  return impl_->generate_candidates(batch, options, /*every=*/true);
}

template <typename T>
void Aben<T>::set_feature_statistics(const Eigen::VectorXf& mean, const Eigen::VectorXf& std) {
  const std::string where = "Aben::set_feature_statistics";
  const AbenConfig& c = impl_->config;
  if (!c.standardise_features)
    throw std::invalid_argument(where + ": the model was built with standardise_features = false");
  const nn::Index n = c.visual_dim();
  if (mean.size() != n || std.size() != n)
    throw std::invalid_argument(where + ": " + std::to_string(mean.size()) + " means and " +
                                std::to_string(std.size()) + " stds for " + std::to_string(n) +
                                " feature rows (target_dim + source_dim + neighbourhood_dim)");
  for (nn::Index i = 0; i < n; ++i)
    if (!(std(i) > 0) || !std::isfinite(std(i)) || !std::isfinite(mean(i)))
      throw std::invalid_argument(where + ": row " + std::to_string(i) + " has mean " +
                                  std::to_string(mean(i)) + " and std " + std::to_string(std(i)) +
                                  " (std must be positive, both finite)");
  impl_->feature_mean->value().col(0) = mean.cast<T>();
  impl_->feature_std->value().col(0) = std.cast<T>();
}

template <typename T>
void Aben<T>::set_embedding(const Eigen::MatrixXf& matrix, bool frozen) {
  const AbenConfig& c = impl_->config;
  const std::string where = "Aben::set_embedding";
  if (frozen != c.freeze_embedding)
    throw std::invalid_argument(
        where + ": frozen = " + (frozen ? "true" : "false") +
        " but the model was built with freeze_embedding = " + (c.freeze_embedding ? "true" : "false") +
        "; set AbenConfig::freeze_embedding before constructing the model");
  if (matrix.cols() != c.vocab_size || matrix.rows() != c.table_dim())
    throw std::invalid_argument(
        where + ": matrix is " + nn::shape_of(matrix) + ", the model's table is (" +
        std::to_string(c.table_dim()) + ", " + std::to_string(c.vocab_size) +
        "); set AbenConfig::embedding_dim to the matrix's row count (and vocab_size to its "
        "column count) before constructing the model");
  if (!matrix.allFinite()) throw std::invalid_argument(where + ": matrix has non-finite values");
  impl_->embedding.set_weights(matrix.cast<T>());
  impl_->bf16_stale = impl_->precision == DecodePrecision::kBf16;
}

DecodePrecision parse_decode_precision(const std::string& name) {
  if (name == "fp32") return DecodePrecision::kFp32;
  if (name == "bf16") return DecodePrecision::kBf16;
  throw std::invalid_argument("decode precision \"" + name + "\": expected fp32 or bf16");
}

const char* decode_precision_name(DecodePrecision p) { return p == DecodePrecision::kBf16 ? "bf16" : "fp32"; }

template <typename T>
void Aben<T>::set_decode_precision(DecodePrecision precision) {
  if (precision == DecodePrecision::kBf16 && !std::is_same_v<T, float>)
    throw std::invalid_argument("Aben::set_decode_precision: bf16 decoding needs Aben<float>");
  impl_->precision = precision;
  if (precision == DecodePrecision::kBf16)
    impl_->pack_bf16_weights();
  else
    impl_->bf16.clear();
}

template <typename T>
DecodePrecision Aben<T>::decode_precision() const {
  return impl_->precision;
}

template <typename T>
void Aben<T>::Impl::pack_bf16_weights() {
  if constexpr (std::is_same_v<T, float>) {
    bf16.clear();
    for (nn::Index id = 0; id < static_cast<nn::Index>(store.entries().size()); ++id)
      if (store.value(id).cols() >= 2) bf16.add(store.value(id));  // not the biases and BN vectors
    if (config.has_context_lab()) {  // Impl::generate's LAB products take conv1's blocks W_m
      const auto w = lab_conv[0]->weight().value();
      for (nn::Index m = 0; m < 3; ++m) bf16.add(w.middleCols(m * config.hidden, config.hidden));
    }
    if (config.has_vab()) {
      decode_weff = vab_weff_compact();
      bf16.add(decode_weff);
    }
  }
  bf16_stale = false;
}

template <typename T>
const AbenBatch<T>& Aben<T>::input_gradients() const {
  return impl_->input_grads;
}

template class Aben<float>;
template class Aben<double>;

}  // namespace aben::model
