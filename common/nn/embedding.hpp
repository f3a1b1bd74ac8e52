#pragma once
// Token embedding: table E (D, V), one column per token id; forward(ids) gathers the columns
// into (D, B). Trainable (a parameter "<name>.weight", backward scatter-adds dy into dE) or
// frozen (a non-trainable buffer: no gradient, Adam leaves it alone — ABEN's BERT embeddings).
// set_weights copies a given (D, V) table in (e.g. BERT's subword embeddings).
#include <span>
#include <string>

#include "aben/nn/params.hpp"

namespace aben::nn {

template <typename T>
class Embedding {
 public:
  Embedding(ParamStore<T>& store, const std::string& name, Index vocab_size, Index dim,
            bool trainable = true);

  // Throws std::invalid_argument naming the position when an id is outside [0, V).
  Mat<T> forward(std::span<const int> ids) const;
  // Accumulates dy (D, B) into dE columns ids[b]; does nothing for a frozen table.
  void backward(const Mat<T>& dy, std::span<const int> ids);

  // table (D, V); throws on a shape mismatch.
  void set_weights(const Mat<T>& table);

  Index vocab_size() const { return vocab_; }
  Index dim() const { return dim_; }
  bool trainable() const { return trainable_; }
  const Param<T>& weight() const { return e_; }  // (D, V)

 private:
  std::string name_;
  Index vocab_, dim_;
  bool trainable_;
  Param<T> e_;  // (D, V)
};

}  // namespace aben::nn
