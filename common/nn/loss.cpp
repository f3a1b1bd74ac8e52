#include "aben/nn/loss.hpp"

#include <cmath>
#include <string>

namespace aben::nn {

Index count_tokens(std::span<const int> targets, int pad_id) {
  Index n = 0;
  for (int t : targets) n += (t != pad_id);
  return n;
}

template <typename T>
CrossEntropyResult softmax_cross_entropy(const Mat<T>& logits, std::span<const int> targets, int pad_id,
                                         T grad_scale, Mat<T>* dlogits, std::span<const T> column_weights) {
  const Index v = logits.rows(), b = logits.cols();
  if (static_cast<Index>(targets.size()) != b)
    throw std::invalid_argument("softmax_cross_entropy: " + std::to_string(targets.size()) + " targets for " +
                                std::to_string(b) + " logit columns");
  if (!column_weights.empty() && static_cast<Index>(column_weights.size()) != b)
    throw std::invalid_argument("softmax_cross_entropy: " + std::to_string(column_weights.size()) +
                                " column weights for " + std::to_string(b) + " logit columns");
  if (dlogits) dlogits->resize(v, b);
  CrossEntropyResult r;
  for (Index j = 0; j < b; ++j) {
    const int t = targets[static_cast<std::size_t>(j)];
    if (t == pad_id) {
      if (dlogits) dlogits->col(j).setZero();
      continue;
    }
    if (t < 0 || t >= v)
      throw std::invalid_argument("softmax_cross_entropy: target " + std::to_string(t) + " in column " +
                                  std::to_string(j) + " is outside the vocabulary [0, " + std::to_string(v) +
                                  ")");
    const auto col = logits.col(j);
    const T mx = col.maxCoeff();
    const T sum = (col.array() - mx).exp().sum();
    const T lse = mx + std::log(sum);
    const T w = column_weights.empty() ? T(1) : column_weights[static_cast<std::size_t>(j)];
    r.loss_sum += static_cast<double>(w * (lse - col(t)));
    ++r.count;
    if (dlogits) {
      const T scale = w * grad_scale;
      dlogits->col(j) = ((col.array() - lse).exp() * scale).matrix();
      (*dlogits)(t, j) -= scale;
    }
  }
  return r;
}

template <typename T>
double softmax_cross_entropy_mean(const Mat<T>& logits, std::span<const int> targets, int pad_id,
                                  Mat<T>* dlogits) {
  const Index n = count_tokens(targets, pad_id);
  const T scale = n > 0 ? T(1) / static_cast<T>(n) : T(0);
  return softmax_cross_entropy<T>(logits, targets, pad_id, scale, dlogits).mean();
}

template CrossEntropyResult softmax_cross_entropy<float>(const Mat<float>&, std::span<const int>, int, float,
                                                         Mat<float>*, std::span<const float>);
template CrossEntropyResult softmax_cross_entropy<double>(const Mat<double>&, std::span<const int>, int,
                                                          double, Mat<double>*, std::span<const double>);
template double softmax_cross_entropy_mean<float>(const Mat<float>&, std::span<const int>, int, Mat<float>*);
template double softmax_cross_entropy_mean<double>(const Mat<double>&, std::span<const int>, int,
                                                   Mat<double>*);

}  // namespace aben::nn
