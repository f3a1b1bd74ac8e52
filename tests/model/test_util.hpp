#pragma once
// Shared by the model tests: a tiny configuration, random batches for it, Adam steps on one batch.
#include <utility>
#include <vector>

#include "aben/model/aben.hpp"
#include "aben/nn/adam.hpp"
#include "aben/nn/rng.hpp"

namespace aben::model::testing {

// A training step's options (not an aggregate initializer: GCC 12 warns on the member left out).
inline TrainStepOptions step_options(double teacher_forcing, bool training) {
  TrainStepOptions o;
  o.teacher_forcing = teacher_forcing;
  o.training = training;
  return o;
}

// The tiny preset with small feature sizes filled in (vocabulary 11: ids 0..4 are special).
inline AbenConfig tiny_config() {
  AbenConfig c = AbenConfig::preset("tiny");
  c.target_dim = 4;
  c.source_dim = 3;
  c.map_channels = 5;
  c.vocab_size = 11;
  return c;
}

template <typename T>
nn::Mat<T> random_mat(nn::Index rows, nn::Index cols, nn::Rng& rng, double scale = 1.0) {
  nn::Mat<T> m(rows, cols);
  for (nn::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<T>(rng.uniform(-scale, scale));
  return m;
}

// x_rel whose target/image part puts the target's box at (x, y, w, h) (fractions of the image);
// the rest zero.
inline RelationFeatures target_box(float x, float y, float w, float h) {
  RelationFeatures r{};
  r[5] = x;
  r[6] = y;
  r[7] = w;
  r[8] = h;
  return r;
}

// Random features for B samples and the given token lists (ids in [5, vocab)).
template <typename T>
AbenBatch<T> random_batch(const AbenConfig& c, const std::vector<std::vector<int>>& tokens,
                          std::uint64_t seed, nn::Index batch = -1) {
  nn::Rng rng(seed);
  const nn::Index b = batch >= 0 ? batch : static_cast<nn::Index>(tokens.size());
  AbenBatch<T> out;
  out.target = random_mat<T>(c.target_dim, b, rng);
  out.source = random_mat<T>(c.source_dim, b, rng);
  out.relation = random_mat<T>(kRelationDim, b, rng);
  out.scene = random_mat<T>(c.map_channels, c.map_h * c.map_w * b, rng);
  if (c.neighbourhood) out.neighbourhood = random_mat<T>(c.neighbourhood_dim(), b, rng);
  out.tokens = tokens;
  return out;
}

// `steps` Adam steps (learning rate 1e-2) on one batch; returns the losses of the first and the last.
inline std::pair<double, double> adam_steps(Aben<float>& model, nn::ParamStore<float>& store,
                                            const AbenBatch<float>& batch, int steps) {
  nn::AdamOptions ao;
  ao.lr = 1e-2;
  nn::Adam<float> adam(store, ao);
  nn::Rng rng(1);
  double first = 0, last = 0;
  for (int i = 0; i < steps; ++i) {
    store.zero_grad();
    const Losses l = model.forward_backward(batch, {}, rng);
    if (i == 0) first = l.total();
    last = l.total();
    adam.step();
  }
  return {first, last};
}

}  // namespace aben::model::testing
