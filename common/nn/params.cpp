#include "aben/nn/params.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace aben::nn {

Init Init::fan_in_uniform(Index fan_in) {
  return uniform(1.0 / std::sqrt(static_cast<double>(std::max<Index>(1, fan_in))));
}
Init Init::he_normal(Index fan_in) {
  return normal(std::sqrt(2.0 / static_cast<double>(std::max<Index>(1, fan_in))));
}

template <typename T>
MatMap<T> Param<T>::value() const {
  if (!store_) throw std::logic_error("Param::value: empty parameter handle");
  return store_->value(id_);
}
template <typename T>
MatMap<T> Param<T>::grad() const {
  if (!store_) throw std::logic_error("Param::grad: empty parameter handle");
  return store_->grad(id_);
}
template <typename T>
const std::string& Param<T>::name() const {
  return store_->entry(id_).name;
}
template <typename T>
Index Param<T>::rows() const {
  return store_->entry(id_).rows;
}
template <typename T>
Index Param<T>::cols() const {
  return store_->entry(id_).cols;
}
template <typename T>
bool Param<T>::trainable() const {
  return store_->entry(id_).trainable;
}

template <typename T>
ParamStore<T>::ParamStore(std::uint64_t seed) : rng_(seed) {}

template <typename T>
Param<T> ParamStore<T>::add(const std::string& name, Index rows, Index cols, const Init& init) {
  return add_entry(name, rows, cols, init, true);
}
template <typename T>
Param<T> ParamStore<T>::add_buffer(const std::string& name, Index rows, Index cols, const Init& init) {
  return add_entry(name, rows, cols, init, false);
}

template <typename T>
Param<T> ParamStore<T>::add_entry(const std::string& name, Index rows, Index cols, const Init& init,
                                  bool trainable) {
  if (name.empty()) throw std::invalid_argument("ParamStore::add: empty tensor name");
  if (by_name_.count(name))
    throw std::invalid_argument("ParamStore::add: duplicate tensor name '" + name + "'");
  if (rows < 0 || cols < 0)
    throw std::invalid_argument("ParamStore::add: '" + name + "' has a negative extent (" +
                                std::to_string(rows) + ", " + std::to_string(cols) + ")");
  constexpr Index kAlign = 16;
  Entry e;
  e.name = name;
  e.rows = rows;
  e.cols = cols;
  e.trainable = trainable;
  Buffer& target = trainable ? values_ : buffers_;
  e.offset = static_cast<Index>(target.size());
  const Index padded = (e.size() + kAlign - 1) / kAlign * kAlign;
  const std::size_t new_size = static_cast<std::size_t>(e.offset + padded);
  target.resize(new_size, T(0));
  if (trainable) {
    grads_.resize(new_size, T(0));
    adam_m_.resize(new_size, T(0));
    adam_v_.resize(new_size, T(0));
  }
  T* p = target.data() + e.offset;
  for (Index i = 0; i < e.size(); ++i) {
    switch (init.kind) {
      case Init::Kind::kUniform:
        p[i] = static_cast<T>(rng_.uniform(-init.a, init.a));
        break;
      case Init::Kind::kNormal:
        p[i] = static_cast<T>(rng_.normal() * init.a);
        break;
      case Init::Kind::kConstant:
        p[i] = static_cast<T>(init.a);
        break;
    }
  }
  const Index id = static_cast<Index>(entries_.size());
  entries_.push_back(std::move(e));
  by_name_.emplace(name, id);
  return Param<T>(this, id);
}

template <typename T>
void ParamStore<T>::zero_grad() {
  if (!grads_.empty()) std::memset(static_cast<void*>(grads_.data()), 0, grads_.size() * sizeof(T));
}

template <typename T>
double ParamStore<T>::grad_norm() const {
  if (grads_.empty()) return 0.0;
  return static_cast<double>(ConstMatMap<T>(grads_.data(), static_cast<Index>(grads_.size()), 1).norm());
}

template <typename T>
Param<T> ParamStore<T>::find(const std::string& name) {
  auto it = by_name_.find(name);
  if (it == by_name_.end()) throw std::out_of_range("ParamStore::find: no tensor named '" + name + "'");
  return Param<T>(this, it->second);
}

template <typename T>
Index ParamStore<T>::trainable_count() const {
  Index n = 0;
  for (const auto& e : entries_)
    if (e.trainable) n += e.size();
  return n;
}

template <typename T>
MatMap<T> ParamStore<T>::value(Index id) {
  const Entry& e = entry(id);
  return MatMap<T>((e.trainable ? values_.data() : buffers_.data()) + e.offset, e.rows, e.cols);
}
template <typename T>
ConstMatMap<T> ParamStore<T>::value(Index id) const {
  const Entry& e = entry(id);
  return ConstMatMap<T>((e.trainable ? values_.data() : buffers_.data()) + e.offset, e.rows, e.cols);
}
template <typename T>
const typename ParamStore<T>::Entry& ParamStore<T>::trainable_entry(Index id, const char* what) const {
  const Entry& e = entry(id);
  if (!e.trainable)
    throw std::logic_error(std::string("ParamStore::") + what + ": '" + e.name +
                           "' is a non-trainable buffer");
  return e;
}
template <typename T>
MatMap<T> ParamStore<T>::grad(Index id) {
  const Entry& e = trainable_entry(id, "grad");
  return MatMap<T>(grads_.data() + e.offset, e.rows, e.cols);
}
template <typename T>
MatMap<T> ParamStore<T>::adam_m(Index id) {
  const Entry& e = trainable_entry(id, "adam_m");
  return MatMap<T>(adam_m_.data() + e.offset, e.rows, e.cols);
}
template <typename T>
MatMap<T> ParamStore<T>::adam_v(Index id) {
  const Entry& e = trainable_entry(id, "adam_v");
  return MatMap<T>(adam_v_.data() + e.offset, e.rows, e.cols);
}
template <typename T>
ConstMatMap<T> ParamStore<T>::adam_m(Index id) const {
  const Entry& e = trainable_entry(id, "adam_m");
  return ConstMatMap<T>(adam_m_.data() + e.offset, e.rows, e.cols);
}
template <typename T>
ConstMatMap<T> ParamStore<T>::adam_v(Index id) const {
  const Entry& e = trainable_entry(id, "adam_v");
  return ConstMatMap<T>(adam_v_.data() + e.offset, e.rows, e.cols);
}

template class Param<float>;
template class Param<double>;
template class ParamStore<float>;
template class ParamStore<double>;

}  // namespace aben::nn
