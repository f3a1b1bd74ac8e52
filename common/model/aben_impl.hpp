#pragma once
// Private to common/model: the layers of Aben<T> and the per-step caches of one forward pass.
// Not installed for other modules; include model/aben.hpp instead.
#include <array>
#include <optional>
#include <vector>

#include "aben/model/aben.hpp"
#include "aben/nn/batchnorm.hpp"
#include "aben/nn/bf16.hpp"
#include "aben/nn/conv.hpp"
#include "aben/nn/dropout.hpp"
#include "aben/nn/embedding.hpp"
#include "aben/nn/linear.hpp"
#include "aben/nn/lstm.hpp"
#include "aben/nn/winograd.hpp"

namespace aben::model {

// Everything one decoding step stores for back-propagation through time.
template <typename T>
struct StepCache {
  using Mat = nn::Mat<T>;
  std::vector<int> in_ids;                 // (B) y_{k-1} fed at this step
  typename nn::Linear<T>::Cache emb_proj;  // embedding projection (E' -> E)
  // VAB
  typename nn::Linear<T>::Cache vab_proj;             // input h_{k-1} (H, B)
  Mat vab_u;                                          // (Cm, B) u = P(h_{k-1})
  Mat vab_dpre1;                                      // (C, P*B) dL/d(conv1 pre-activation), backward
  std::array<typename nn::Conv2d<T>::Cache, 4> conv;  // inputs of conv2..4 (conv[0] unused)
  std::array<Mat, 4> relu;                            // (C, P*B) outputs of ReLU 1..4
  typename nn::Conv2d<T>::Cache att_conv;             // input relu[2]
  Mat vis_att;                                        // (1, P*B) sigmoid attention map
  typename nn::Linear<T>::Cache vab_cls;              // input GAP(relu4) (C, B)
  typename nn::Linear<T>::Cache vab_out;              // input GAP(att .* v_f) (Cm, B)
  // decoder
  nn::LstmStepCache<T> lstm;
  // LAB
  Mat context;                                         // (H, N*B) c_k
  std::array<typename nn::Conv1d<T>::Cache, 3> lconv;  // lconv[0] only without shared products
  std::array<typename nn::BatchNorm<T>::Cache, 3> lbn;
  std::array<Mat, 3> lrelu;                 // (H, N*B)
  typename nn::Conv1d<T>::Cache latt_conv;  // input lrelu[1]
  typename nn::BatchNorm<T>::Cache latt_bn;
  Mat lin_att;                            // (1, N*B) a_k
  typename nn::Linear<T>::Cache lab_cls;  // input flatten(lrelu[2]) (N*H, B)
  // multi-abn's latent linguistic branch
  typename nn::Linear<T>::Cache latent_fc, latent_att;
  Mat latent_relu, latent_h;  // g_k (H, B); h_k, which l_k scales
  // generation branch
  std::array<typename nn::Linear<T>::Cache, 3> gen;
  std::array<Mat, 2> gen_relu;  // (G, B)
  std::array<typename nn::Dropout<T>::Cache, 2> gen_drop;
  // loss gradients w.r.t. the three branches' logits (V, B), filled in the forward pass
  Mat dlogit_v, dlogit_l, dlogit_g;
};

// The outputs of one step.
template <typename T>
struct StepOutput {
  nn::Mat<T> h;                          // (H, B) top LSTM output h_k
  nn::Mat<T> logit_v, logit_l, logit_g;  // (V, B)
  nn::Mat<T> vis_att;                    // (1, P*B); empty for vse
  nn::Mat<T> lin_att;                    // (1, N*B); empty for the baselines (multi-abn's a_k,
                                         // over latent dimensions, is no attention over words)
};

// What a training pass keeps of its forward sequence for back-propagation through time.
template <typename T>
struct SequenceTrace {
  std::vector<std::vector<int>> targets;  // per step (B): what the step predicts, [PAD] past the end
  nn::Mat<T> xe;                          // (H, B) x_e
  nn::Mat<T> vf, a0, weff, wst;           // see step(); wst = lab_wst()
  std::vector<nn::Mat<T>> hist, q;        // top outputs h_0 = x_e, h_1..; q[j] = wst hist[j]
  bool drop_features = false;
  typename nn::Dropout<T>::Cache feature_drop_cache;
  typename nn::Linear<T>::Cache enc_cache;
  typename nn::Conv2d<T>::Cache a0_cache;
};

template <typename T>
struct Aben<T>::Impl {
  using Mat = nn::Mat<T>;

  Impl(const AbenConfig& c, nn::ParamStore<T>& s);

  // The VAB's first convolution of z = v_f + P(h) splits (it is linear) into conv1(v_f), the same
  // at every step (`a0`, bias included, computed once per batch), and the convolution of the
  // per-sample constant map P(h), which at pixel p is Weff_p P(h) with Weff_p the sum of the
  // kernel taps that fall inside the map at p: one (P*C, Cm) x (Cm, B) product per step.
  Mat vab_weff() const;  // (P*C, Cm) rows p*C..p*C+C-1 = Weff_p
  // Weff_p depends only on which taps fall inside the map at p (top/bottom row, left/right
  // column): at most 9 distinct matrices, 9 of 49 on the unpooled 7x7 map. Decoding streams only
  // those: (K*C, Cm), block k = Weff of the pixels with vab_pixel_class[p] == k. step() takes
  // either form (told apart by the row count); the compact one gives the same products.
  Mat vab_weff_compact() const;
  std::vector<nn::Index> vab_pixel_class;    // (P) class of each pixel, classes in pixel order
  nn::Index vab_classes = 0;                 // K
  void vab_weff_backward(const Mat& dweff);  // accumulates dWeff into conv1's weight gradient
  template <typename Tap>
  void for_each_inside_tap(Tap&& tap) const;
  // The LAB's first Conv1d over the sliding context: its output at slot t is
  // sum_m W_m c(t - 1 + m), so the products W_m h_j (stacked: Wst h_j, Wst (3H, H)) are computed
  // once per h_j and shared by the N steps whose window holds h_j.
  Mat lab_wst() const;  // (3H, H) block m = W_m = conv1 weight columns [m*H, (m+1)*H)
  void lab_wst_backward(const Mat& dwst);
  // conv1 output (H, N*B) at step s from the products q[j] = Wst hist[j] (slot t holds index
  // max(0, s + 1 - N + t)); and its adjoint, accumulating into dq.
  void lab_pre1_from_products(const std::vector<Mat>& q, nn::Index s, Mat& pre1) const;
  void lab_pre1_backward(const Mat& dpre1, nn::Index s, std::vector<Mat>& dq) const;

  // One decoding step. `vf` (Cm, P*B) is the (pooled) scene map, `a0` (C, P*B) = conv1(vf) and
  // `weff` = vab_weff(); `h_prev` = h_{k-1} (top layer, x_e at the first step), `context`
  // (H, N*B) = c_k, `ids` = y_{k-1}. `lab_pre1` (H, N*B), when given, is the LAB's first
  // convolution of the context already computed from shared products. Fills `out` and, with a
  // cache, everything backward needs. Without `side_heads` (decoding) the VAB's conv4 + P_v and the
  // LAB's conv3 + P_l are skipped: P_g and both attention maps do not depend on them.
  void step(const std::vector<int>& ids, const Mat& vf, const Mat& a0, const Mat& weff, const Mat& h_prev,
            const nn::LstmState<T>& prev, nn::LstmState<T>& next, const Mat& context, const Mat* lab_pre1,
            bool training, StepCache<T>* cache, StepOutput<T>& out, bool side_heads = true);
  // The parts of step(): the VAB (returns v_k), the LAB and generation branch of aben, and the
  // baselines' heads (architecture multi-abn or vse) on out.h.
  Mat vab_forward(const Mat& vf, const Mat& a0, const Mat& weff, const Mat& h_prev, StepCache<T>* cache,
                  StepOutput<T>& out, bool side_heads);
  void lab_and_generation_forward(const Mat& context, const Mat* lab_pre1, bool training, StepCache<T>* cache,
                                  StepOutput<T>& out, bool side_heads);
  void baseline_heads_forward(bool training, StepCache<T>* cache, StepOutput<T>& out, bool side_heads);
  void baseline_heads_backward(StepCache<T>& cache, Mat& dh);  // adds dL/dh_k into dh
  // Backward of the two heads of one step (generation branch, LAB): adds dL/dh_k into dh, sets
  // dcontext = dL/dc_k except the path through the first LAB convolution when `dlab_pre1` is
  // given (then it receives dL/d(conv1 output) instead).
  void step_backward_heads(StepCache<T>& cache, Mat& dh, Mat& dcontext, Mat* dlab_pre1);
  // Backward of the decoder and the VAB: takes the complete dL/dh_k and the LSTM dstate (dL/d
  // state after the step; on return before it), adds dL/dh_{k-1} into dh_prev, the attention
  // path's dL/dv_f into dvf and conv1's pre-activation gradient into da0 (the caller turns the
  // sum over steps into conv1's v_f-part gradients once).
  void step_backward_core(StepCache<T>& cache, const Mat& dh, nn::LstmState<T>& dstate, const Mat& vf,
                          const Mat& weff, Mat& dvf, Mat& da0, Mat& dh_prev);

  Losses run(const AbenBatch<T>& batch, const TrainStepOptions& options, nn::Rng& rng, bool backward);
  // The steps of run(): the forward pass over the sequence (filling `trace`, and the step caches
  // when `backward`), and back-propagation through time from what it kept.
  void check_train_options(const TrainStepOptions& options) const;
  void encode_sequence_inputs(const AbenBatch<T>& batch, bool training, nn::Rng& rng, bool backward,
                              SequenceTrace<T>& trace);
  Losses run_sequence(const AbenBatch<T>& batch, const TrainStepOptions& options, nn::Rng& rng, bool backward,
                      SequenceTrace<T>& trace);
  void backward_sequence(const SequenceTrace<T>& trace);
  void shared_products_backward(const SequenceTrace<T>& trace, const std::vector<Mat>& dq);
  void set_input_grads(const SequenceTrace<T>& trace, Mat dxf, const Mat& dvf);
  // `every`: all finished hypotheses of each sample, else only the best.
  std::vector<std::vector<Generation>> generate_candidates(const AbenBatch<T>& batch,
                                                           const DecodeOptions& options, bool every);

  void check_batch(const AbenBatch<T>& batch, bool need_tokens) const;
  Mat encode_input(const AbenBatch<T>& batch) const;  // x_f (Dt+Ds+15, B)
  Mat pooled_scene(const Mat& scene) const;           // v_f as the VAB sees it (Cm, P*B)
  // c_k from the history of top outputs: slot t holds hist[max(0, s + 1 - N + t)].
  void build_context(const std::vector<Mat>& hist, nn::Index s, Mat& context) const;

  std::vector<Mat> save_running_stats() const;
  void restore_running_stats(const std::vector<Mat>& saved);

  AbenConfig config;
  nn::ParamStore<T>& store;
  nn::Index pixels = 0;  // P: pixels of the map the VAB convolves
  // encoder
  nn::Linear<T> enc;                                      // (Dt+Ds+15) -> H
  std::optional<nn::Param<T>> feature_mean, feature_std;  // (Dt+Ds, 1) buffers (standardise_features)
  // embedding
  nn::Embedding<T> embedding;             // (E', V)
  std::optional<nn::Linear<T>> emb_proj;  // E' -> E when E' != E
  // VAB
  // (The layers an architecture has no use for are left empty: config.has_vab(), has_context_lab().)
  std::optional<nn::Linear<T>> vab_proj;                 // H -> Cm           P(h)
  std::array<std::optional<nn::Conv2d<T>>, 4> vab_conv;  // 3x3, pad 1, C channels
  // conv2..4 in Winograd form for the steps of one run() (forward_backward, loss, evaluate),
  // when nn::Winograd3x3::chosen_for says so: prepared at its start, flushed and cleared at its end,
  // so decoding and the next pass (new weights) never see them.
  std::array<std::optional<nn::Winograd3x3<T>>, 4> vab_wino;
  void prepare_vab_winograd(nn::Index batch);
  Mat vab_conv_forward(std::size_t i, const Mat& x, nn::Spatial map, StepCache<T>* cache) const;
  Mat vab_conv_backward(std::size_t i, const Mat& dy, const typename nn::Conv2d<T>::Cache& cache);
  std::optional<nn::Conv2d<T>> vab_att;  // 1x1, C -> 1
  std::optional<nn::Linear<T>> vab_cls;  // C -> V            P_v
  nn::Linear<T> vab_out;                 // Cm -> H           v_k (vse: of GAP(v_f))
  // decoder
  nn::Lstm<T> lstm;  // input E + H, hidden H
  // LAB
  std::array<std::optional<nn::Conv1d<T>>, 3> lab_conv;  // k3 p1, H -> H (no bias: BN follows)
  std::array<std::optional<nn::BatchNorm<T>>, 3> lab_bn;
  std::optional<nn::Conv1d<T>> lab_att;        // 1x1, H -> 1 (no bias: BN follows)
  std::optional<nn::BatchNorm<T>> lab_att_bn;  // 1 channel
  std::optional<nn::Linear<T>> lab_cls;        // N*H -> V          P_l (multi-abn: H -> V of g_k)
  // multi-abn's linguistic branch in the latent space: g_k = ReLU(FC(h_k)), P_l = FC(g_k),
  // a_k = sigmoid(FC(g_k)) (H, B), perception input l_k = (1 + a_k) .* h_k
  std::optional<nn::Linear<T>> latent_fc, latent_att;  // H -> H, H -> H
  // generation branch (aben); the baselines' output layer gen_out predicts from l_k (multi-abn)
  // or h_k (vse), after dropout gen_drop[0]
  std::optional<nn::Linear<T>> gen1, gen2;  // H + N*H -> G -> G
  nn::Linear<T> gen_out;                    // G -> V (baselines: H -> V)
  std::array<nn::Dropout<T>, 2> gen_drop;
  nn::Dropout<T> feature_drop;  // on the target and source rows of x_f

  AbenBatch<T> input_grads;
  std::vector<StepCache<T>> caches;  // reused between calls (one per step)

  // Decoding precision: with kBf16, generate() runs in a scope of `bf16`, which holds bf16 copies
  // of every weight matrix decoding multiplies (the store's, the LAB conv1 blocks and the compact
  // VAB Weff, kept in `decode_weff`), remade when `bf16_stale`.
  DecodePrecision precision = DecodePrecision::kFp32;
  nn::Bf16Weights bf16;
  Mat decode_weff;
  bool bf16_stale = false;
  void pack_bf16_weights();
};

}  // namespace aben::model
