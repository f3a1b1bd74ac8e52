#pragma once
// The parameter store: every trainable tensor of a model lives in ONE contiguous value buffer,
// with ONE gradient buffer and the Adam moments (m, v) beside it, at the same offsets.
// Non-trainable state (BatchNorm running statistics, frozen embeddings) lives in a separate
// buffer region that the optimiser and the gradient norm never touch but checkpoints include.
//
// Layers register their tensors by name in their constructor (`add`, `add_buffer`) and keep a
// Param handle. A handle gives Eigen::Map views (`value()`, `grad()`) computed on each call, so
// adding tensors later (which may move the buffers) never leaves a layer with a stale pointer;
// only a Map held across an `add` call goes stale. Initialisation is deterministic from the
// store's seed and the order of registration (splitmix64 + Box-Muller, see rng.hpp).
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "aben/nn/rng.hpp"
#include "aben/nn/tensor.hpp"

namespace aben::nn {

struct Init {
  enum class Kind { kUniform, kNormal, kConstant };
  Kind kind = Kind::kConstant;
  double a = 0.0;  // uniform: bound (values in [-a, a]); normal: standard deviation; constant: value

  static Init uniform(double bound) { return {Kind::kUniform, bound}; }
  static Init normal(double stddev) { return {Kind::kNormal, stddev}; }
  static Init constant(double value) { return {Kind::kConstant, value}; }
  static Init zeros() { return constant(0.0); }
  static Init ones() { return constant(1.0); }
  // PyTorch's default for Linear / Conv weights and biases: U(-1/sqrt(fan_in), 1/sqrt(fan_in)).
  static Init fan_in_uniform(Index fan_in);
  // He et al. for ReLU layers: N(0, 2 / fan_in).
  static Init he_normal(Index fan_in);
};

template <typename T>
class ParamStore;

// A named tensor in a ParamStore. Cheap to copy; valid while its store lives.
template <typename T>
class Param {
 public:
  Param() = default;
  bool valid() const { return store_ != nullptr; }
  MatMap<T> value() const;
  // Throws std::logic_error for a non-trainable buffer (it has no gradient).
  MatMap<T> grad() const;
  const std::string& name() const;
  Index rows() const;
  Index cols() const;
  bool trainable() const;

 private:
  friend class ParamStore<T>;
  Param(ParamStore<T>* store, Index id) : store_(store), id_(id) {}
  ParamStore<T>* store_ = nullptr;
  Index id_ = -1;
};

template <typename T>
class ParamStore {
 public:
  struct Entry {
    std::string name;
    Index rows = 0, cols = 0;
    Index offset = 0;  // into values()/grads() (trainable) or buffers() (not trainable)
    bool trainable = true;
    Index size() const { return rows * cols; }
  };

  explicit ParamStore(std::uint64_t seed = 1);
  ParamStore(const ParamStore&) = delete;
  ParamStore& operator=(const ParamStore&) = delete;

  // Registers a trainable (rows, cols) tensor; throws std::invalid_argument on a duplicate name
  // or a negative extent. Its gradient starts at zero.
  Param<T> add(const std::string& name, Index rows, Index cols, const Init& init);
  // Registers a non-trainable tensor (no gradient, skipped by Adam and clipping).
  Param<T> add_buffer(const std::string& name, Index rows, Index cols, const Init& init);

  // Sets every gradient to zero: one call, one memset over the gradient buffer.
  void zero_grad();
  // Euclidean norm of the whole gradient buffer.
  double grad_norm() const;

  bool contains(const std::string& name) const { return by_name_.count(name) != 0; }
  // Throws std::out_of_range naming the tensor when absent.
  Param<T> find(const std::string& name);
  const std::vector<Entry>& entries() const { return entries_; }
  const Entry& entry(Index id) const { return entries_.at(static_cast<std::size_t>(id)); }

  // Number of trainable scalars (the length of values(), grads(), adam_m(), adam_v(); segments
  // are padded to 16 scalars, padding stays zero).
  Index size() const { return static_cast<Index>(values_.size()); }
  Index trainable_count() const;  // scalars in trainable tensors, without padding
  T* values() { return values_.data(); }
  const T* values() const { return values_.data(); }
  T* grads() { return grads_.data(); }
  const T* grads() const { return grads_.data(); }
  T* adam_m() { return adam_m_.data(); }
  const T* adam_m() const { return adam_m_.data(); }
  T* adam_v() { return adam_v_.data(); }
  const T* adam_v() const { return adam_v_.data(); }
  T* buffers() { return buffers_.data(); }
  const T* buffers() const { return buffers_.data(); }

  MatMap<T> value(Index id);
  MatMap<T> grad(Index id);
  ConstMatMap<T> value(Index id) const;
  ConstMatMap<T> adam_m(Index id) const;
  ConstMatMap<T> adam_v(Index id) const;
  MatMap<T> adam_m(Index id);
  MatMap<T> adam_v(Index id);

  Rng& rng() { return rng_; }

 private:
  using Buffer = std::vector<T, Eigen::aligned_allocator<T>>;
  Param<T> add_entry(const std::string& name, Index rows, Index cols, const Init& init, bool trainable);
  // The entry's segment of a trainable-only buffer (grads, Adam moments); `what` names the
  // accessor when the entry is a non-trainable buffer.
  const Entry& trainable_entry(Index id, const char* what) const;

  std::vector<Entry> entries_;
  std::unordered_map<std::string, Index> by_name_;
  Buffer values_, grads_, adam_m_, adam_v_;  // (size()) each, same offsets
  Buffer buffers_;                           // non-trainable tensors
  Rng rng_;
};

}  // namespace aben::nn
