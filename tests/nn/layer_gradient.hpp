#pragma once
// The gradient check of a layer with a weight and a bias (Linear, Conv1d, Conv2d, BatchNorm),
// in the mlpack CheckGradient way: one forward with a cache and one backward of the random
// projection loss L = sum(R .* y) (so dy = R), then the weight, bias and input gradients against
// central differences of L, each at check_gradient's default tolerance.
#include <gtest/gtest.h>

#include <functional>

#include "aben/nn/gradcheck.hpp"
#include "aben/nn/params.hpp"
#include "test_util.hpp"

namespace aben::nn::testing {

// `forward(x, cache)` runs the layer's forward on x with its geometry or mode bound; with a null
// cache it is the forward that the loss recomputes.
template <typename Layer>
void expect_layer_gradients_match(
    ParamStore<double>& store, Layer& layer, Mat<double>& x, const Mat<double>& r,
    const std::function<Mat<double>(const Mat<double>&, typename Layer::Cache*)>& forward) {
  typename Layer::Cache cache;
  forward(x, &cache);
  store.zero_grad();
  const Mat<double> dx = layer.backward(r, cache);
  auto loss = [&] { return project(forward(x, nullptr), r); };
  const Mat<double> dw = layer.weight().grad(), db = layer.bias().grad();
  auto rw = check_gradient(loss, layer.weight().value(), dw);
  auto rb = check_gradient(loss, layer.bias().value(), db);
  auto rx = check_gradient(loss, x, dx);
  EXPECT_TRUE(rw.ok()) << "weight: " << rw.describe();
  EXPECT_TRUE(rb.ok()) << "bias: " << rb.describe();
  EXPECT_TRUE(rx.ok()) << "input: " << rx.describe();
}

}  // namespace aben::nn::testing
