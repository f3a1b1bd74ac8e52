#include "model/aben.hpp"

#include <stdexcept>

namespace aben::model {

template <typename T>
struct Aben<T>::Impl {
  AbenConfig config;
  nn::ParamStore<T>* store = nullptr;
  AbenBatch<T> input_grads;
};

template <typename T>
Aben<T>::Aben(const AbenConfig& config, nn::ParamStore<T>& store) : impl_(std::make_unique<Impl>()) {
  impl_->config = config;
  impl_->store = &store;
}
template <typename T>
Aben<T>::~Aben() = default;
template <typename T>
const AbenConfig& Aben<T>::config() const { return impl_->config; }
template <typename T>
nn::ParamStore<T>& Aben<T>::store() { return *impl_->store; }
template <typename T>
Losses Aben<T>::forward_backward(const AbenBatch<T>&, const TrainStepOptions&, nn::Rng&) {
  throw std::logic_error("Aben::forward_backward: not implemented yet");
}
template <typename T>
Losses Aben<T>::evaluate(const AbenBatch<T>&) const { throw std::logic_error("Aben::evaluate: not implemented yet"); }
template <typename T>
Losses Aben<T>::loss(const AbenBatch<T>&, const TrainStepOptions&, nn::Rng&) const {
  throw std::logic_error("Aben::loss: not implemented yet");
}
template <typename T>
std::vector<Generation> Aben<T>::generate(const AbenBatch<T>&, const DecodeOptions&) const {
  throw std::logic_error("Aben::generate: not implemented yet");
}
template <typename T>
void Aben<T>::set_embedding(const Eigen::MatrixXf&, bool) {
  throw std::logic_error("Aben::set_embedding: not implemented yet");
}
template <typename T>
const AbenBatch<T>& Aben<T>::input_gradients() const { return impl_->input_grads; }

template class Aben<float>;
template class Aben<double>;

}  // namespace aben::model
