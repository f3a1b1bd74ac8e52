#pragma once
// Private to common/model: the layers of Aben<T> and the per-step caches of one forward pass.
// Not installed for other modules; include model/aben.hpp instead.
#include "model/aben.hpp"
#include "nn/batchnorm.hpp"
#include "nn/conv.hpp"
#include "nn/dropout.hpp"
#include "nn/embedding.hpp"
#include "nn/linear.hpp"
#include "nn/lstm.hpp"

#include <array>
#include <optional>
#include <vector>

namespace aben::model {

// Everything one decoding step stores for back-propagation through time.
template <typename T>
struct StepCache {
  using Mat = nn::Mat<T>;
  std::vector<int> in_ids;                              // (B) y_{k-1} fed at this step
  typename nn::Linear<T>::Cache emb_proj;               // embedding projection (E' -> E)
  // VAB
  typename nn::Linear<T>::Cache vab_proj;               // input h_{k-1} (H, B)
  std::array<typename nn::Conv2d<T>::Cache, 4> conv;    // inputs of conv1..4
  std::array<Mat, 4> relu;                              // (C, P*B) outputs of ReLU 1..4
  typename nn::Conv2d<T>::Cache att_conv;               // input relu[2]
  Mat vis_att;                                          // (1, P*B) sigmoid attention map
  typename nn::Linear<T>::Cache vab_cls;                // input GAP(relu4) (C, B)
  typename nn::Linear<T>::Cache vab_out;                // input GAP(att .* v_f) (Cm, B)
  // decoder
  nn::LstmStepCache<T> lstm;
  // LAB
  Mat context;                                          // (H, N*B) c_k
  std::array<typename nn::Conv1d<T>::Cache, 3> lconv;
  std::array<typename nn::BatchNorm<T>::Cache, 3> lbn;
  std::array<Mat, 3> lrelu;                             // (H, N*B)
  typename nn::Conv1d<T>::Cache latt_conv;              // input lrelu[1]
  typename nn::BatchNorm<T>::Cache latt_bn;
  Mat lin_att;                                          // (1, N*B) a_k
  typename nn::Linear<T>::Cache lab_cls;                // input flatten(lrelu[2]) (N*H, B)
  // generation branch
  std::array<typename nn::Linear<T>::Cache, 3> gen;
  std::array<Mat, 2> gen_relu;                          // (G, B)
  std::array<typename nn::Dropout<T>::Cache, 2> gen_drop;
  // loss gradients w.r.t. the three branches' logits (V, B), filled in the forward pass
  Mat dlogit_v, dlogit_l, dlogit_g;
};

// The outputs of one step.
template <typename T>
struct StepOutput {
  nn::Mat<T> h;                          // (H, B) top LSTM output h_k
  nn::Mat<T> logit_v, logit_l, logit_g;  // (V, B)
  nn::Mat<T> vis_att;                    // (1, P*B)
  nn::Mat<T> lin_att;                    // (1, N*B)
};

template <typename T>
struct Aben<T>::Impl {
  using Mat = nn::Mat<T>;

  Impl(const AbenConfig& c, nn::ParamStore<T>& s);

  // One decoding step. `vf` (Cm, P*B) is the (pooled) scene map, `h_prev` = h_{k-1} (top layer,
  // x_e at the first step), `context` (H, N*B) = c_k, `ids` = y_{k-1}. Fills `out` and, with a
  // cache, everything backward needs.
  void step(const std::vector<int>& ids, const Mat& vf, const Mat& h_prev, const nn::LstmState<T>& prev,
            nn::LstmState<T>& next, const Mat& context, bool training, StepCache<T>* cache, StepOutput<T>& out);
  // Backward of one step: takes dL/dh_k (complete) and the LSTM dstate (dL/d state after the
  // step), returns through `dh_prev` (+=) the gradient w.r.t. h_{k-1}, through dcontext the
  // gradient w.r.t. c_k, accumulates dvf (+=); updates dstate to dL/d state before the step.
  void step_backward_heads(StepCache<T>& cache, Mat& dh, Mat& dcontext);
  void step_backward_core(StepCache<T>& cache, const Mat& dh, nn::LstmState<T>& dstate, const Mat& vf, Mat& dvf,
                          Mat& dh_prev);

  Losses run(const AbenBatch<T>& batch, const TrainStepOptions& options, nn::Rng& rng, bool backward);
  std::vector<Generation> generate(const AbenBatch<T>& batch, const DecodeOptions& options);

  void check_batch(const AbenBatch<T>& batch, bool need_tokens) const;
  Mat encode_input(const AbenBatch<T>& batch) const;  // x_f (Dt+Ds+15, B)
  Mat pooled_scene(const Mat& scene) const;            // v_f as the VAB sees it (Cm, P*B)
  // c_k from the history of top outputs: slot t holds hist[max(0, s + 1 - N + t)].
  void build_context(const std::vector<Mat>& hist, nn::Index s, Mat& context) const;

  std::vector<Mat> save_running_stats() const;
  void restore_running_stats(const std::vector<Mat>& saved);

  AbenConfig config;
  nn::ParamStore<T>& store;
  nn::Index pixels = 0;  // P: pixels of the map the VAB convolves
  // encoder
  nn::Linear<T> enc;                        // (Dt+Ds+15) -> H
  // embedding
  nn::Embedding<T> embedding;               // (E', V)
  std::optional<nn::Linear<T>> emb_proj;    // E' -> E when E' != E
  // VAB
  nn::Linear<T> vab_proj;                   // H -> Cm           P(h)
  std::array<std::optional<nn::Conv2d<T>>, 4> vab_conv;  // 3x3, pad 1, C channels
  nn::Conv2d<T> vab_att;                    // 1x1, C -> 1
  nn::Linear<T> vab_cls;                    // C -> V            P_v
  nn::Linear<T> vab_out;                    // Cm -> H           v_k
  // decoder
  nn::Lstm<T> lstm;                         // input E + H, hidden H
  // LAB
  std::array<std::optional<nn::Conv1d<T>>, 3> lab_conv;  // k3 p1, H -> H (no bias: BN follows)
  std::array<std::optional<nn::BatchNorm<T>>, 3> lab_bn;
  nn::Conv1d<T> lab_att;                    // 1x1, H -> 1 (no bias: BN follows)
  nn::BatchNorm<T> lab_att_bn;              // 1 channel
  nn::Linear<T> lab_cls;                    // N*H -> V          P_l
  // generation branch
  nn::Linear<T> gen1, gen2, gen_out;        // H + N*H -> G -> G -> V
  std::array<nn::Dropout<T>, 2> gen_drop;

  AbenBatch<T> input_grads;
  std::vector<StepCache<T>> caches;         // reused between calls (one per step)
};

}  // namespace aben::model
