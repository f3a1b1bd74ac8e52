#include "aben/nn/embedding.hpp"

namespace aben::nn {

template <typename T>
Embedding<T>::Embedding(ParamStore<T>& store, const std::string& name, Index vocab_size, Index dim,
                        bool trainable)
    : name_(name), vocab_(vocab_size), dim_(dim), trainable_(trainable) {
  require(vocab_size > 0 && dim > 0, "Embedding '" + name + "'", "vocabulary and dimension must be positive");
  e_ = trainable ? store.add(name + ".weight", dim, vocab_size, Init::normal(1.0))
                 : store.add_buffer(name + ".weight", dim, vocab_size, Init::normal(1.0));
}

template <typename T>
Mat<T> Embedding<T>::forward(std::span<const int> ids) const {
  const auto table = e_.value();
  Mat<T> y(dim_, static_cast<Index>(ids.size()));
  for (std::size_t b = 0; b < ids.size(); ++b) {
    const int id = ids[b];
    require(id >= 0 && id < vocab_, "Embedding '" + name_ + "' forward",
            "token id " + std::to_string(id) + " at position " + std::to_string(b) + " is outside [0, " +
                std::to_string(vocab_) + ")");
    y.col(static_cast<Index>(b)) = table.col(id);
  }
  return y;
}

template <typename T>
void Embedding<T>::backward(const Mat<T>& dy, std::span<const int> ids) {
  require_shape(dy, dim_, static_cast<Index>(ids.size()), "Embedding '" + name_ + "' backward dy");
  if (!trainable_) return;
  auto g = e_.grad();
  for (std::size_t b = 0; b < ids.size(); ++b) {
    const int id = ids[b];
    require(id >= 0 && id < vocab_, "Embedding '" + name_ + "' backward",
            "token id " + std::to_string(id) + " at position " + std::to_string(b) +
                " is outside the vocabulary");
    g.col(id) += dy.col(static_cast<Index>(b));
  }
}

template <typename T>
void Embedding<T>::set_weights(const Mat<T>& table) {
  require_shape(table, dim_, vocab_, "Embedding '" + name_ + "' set_weights");
  e_.value() = table;
}

template class Embedding<float>;
template class Embedding<double>;

}  // namespace aben::nn
