#pragma once
// Softmax cross-entropy over logits (V, B), one target id per column, with a padding mask:
// columns whose target equals `pad_id` contribute neither loss nor gradient.
//
// For a loss that is a token mean over a WHOLE sequence decoded step by step (ABEN's L_v, L_l,
// L_g), count the non-padding tokens of the batch first (`count_tokens`) and call
// softmax_cross_entropy at each step with grad_scale = 1 / count: the step gradients then add up
// to the gradient of the token mean and result.loss_sum / count sums to it too.
#include <span>

#include "aben/nn/tensor.hpp"

namespace aben::nn {

struct CrossEntropyResult {
  double loss_sum = 0.0;  // sum of -log p(target) over non-padding columns
  Index count = 0;        // non-padding columns
  double mean() const { return count > 0 ? loss_sum / static_cast<double>(count) : 0.0; }
};

// When dlogits is given it is resized to (V, B) and set to grad_scale * (softmax - onehot) for
// non-padding columns, zero for padding ones. Throws std::invalid_argument naming the column
// when targets.size() != B or a target is outside [0, V) (and is not pad_id).
//
// `column_weights` (empty, or one per column) weighs each column's loss and gradient: loss_sum
// becomes sum_j w_j * -log p(target_j), the gradient w_j * grad_scale * (softmax - onehot).
// Weights may be negative (a policy gradient pushes unrewarded samples down); count still counts
// the non-padding columns.
template <typename T>
CrossEntropyResult softmax_cross_entropy(const Mat<T>& logits, std::span<const int> targets, int pad_id,
                                         T grad_scale, Mat<T>* dlogits,
                                         std::span<const T> column_weights = {});

// Token mean over the non-padding columns of this one call (gradient scaled by 1 / count).
template <typename T>
double softmax_cross_entropy_mean(const Mat<T>& logits, std::span<const int> targets, int pad_id,
                                  Mat<T>* dlogits);

// Number of targets different from pad_id.
Index count_tokens(std::span<const int> targets, int pad_id);

}  // namespace aben::nn
