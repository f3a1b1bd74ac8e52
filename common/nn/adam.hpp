#pragma once
// Adam (Kingma & Ba, with bias correction, PyTorch's update) over a whole ParamStore:
//   m = b1 m + (1 - b1) g;  v = b2 v + (1 - b2) g^2
//   p -= lr * (m / (1 - b1^t)) / (sqrt(v / (1 - b2^t)) + eps)        (+ lr * wd * p if wd > 0)
// ABEN's defaults: lr 1e-4, beta1 0.7, beta2 0.99999, eps 1e-8. The moments live in the store
// (adam_m(), adam_v()) beside values and gradients; step() is one pass over the buffers and
// leaves non-trainable buffers alone. step() does not zero the gradients.
#include <cstdint>

#include "aben/nn/params.hpp"

namespace aben::nn {

struct AdamOptions {
  double lr = 1e-4;
  double beta1 = 0.7;
  double beta2 = 0.99999;
  double eps = 1e-8;
  double weight_decay = 0.0;  // L2 added to the gradient (PyTorch Adam's weight_decay)
};

template <typename T>
class Adam {
 public:
  explicit Adam(ParamStore<T>& store, const AdamOptions& options = {});

  void step();

  std::int64_t steps() const { return t_; }
  void set_steps(std::int64_t t) { t_ = t; }  // when restoring a checkpoint
  const AdamOptions& options() const { return opt_; }
  void set_lr(double lr) { opt_.lr = lr; }

 private:
  ParamStore<T>& store_;
  AdamOptions opt_;
  std::int64_t t_ = 0;
};

// Scales all gradients so their global Euclidean norm is at most max_norm; returns the norm
// before clipping. (Non-finite norms are returned unchanged and nothing is scaled.)
template <typename T>
double clip_grad_norm(ParamStore<T>& store, double max_norm);

}  // namespace aben::nn
