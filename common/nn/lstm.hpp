#pragma once
// Multi-layer LSTM (PyTorch's equations, gate order i, f, g, o):
//   [i f g o] = W_l [x; h_prev] + b_l      W_l (4H, in_l + H) = [W_ih | W_hh], b_l (4H, 1)
//   i, f, o = sigmoid(.), g = tanh(.), c = f .* c_prev + i .* g, h = o .* tanh(c)
// Layer l > 0 takes layer l-1's h as input. All states are (H, B), inputs (in, B).
//
// Two ways to run it, with identical results:
//  * step by step (ABEN's decoder: the input at step k depends on h_{k-1}):
//      step_forward(x, prev, next, &cache) -> top h;  one LstmStepCache per step.
//      step_backward(dh_top, dstate, cache) -> dx;  dstate carries dL/dh, dL/dc per layer:
//      on entry the gradient w.r.t. `next` (from later steps; empty = zeros), on return the
//      gradient w.r.t. `prev`. Walk the steps backwards with one dstate: that is BPTT.
//  * over a whole sequence (inputs known in advance): forward(xs, init, &cache, &final) runs
//    layer by layer with one big input GEMM per layer; backward(dhs, dstate, cache) likewise.
// backward accumulates parameter gradients (+=) and returns input gradients.
#include <string>
#include <vector>

#include "aben/nn/params.hpp"

namespace aben::nn {

template <typename T>
struct LstmState {
  std::vector<Mat<T>> h;  // num_layers x (H, B)
  std::vector<Mat<T>> c;  // num_layers x (H, B)
  bool empty() const { return h.empty(); }
};

template <typename T>
struct LstmStepCache {
  struct Layer {
    Mat<T> xh;      // (in_l + H, B)  [x; h_prev]
    Mat<T> gates;   // (4H, B)        activated i, f, g, o
    Mat<T> c_prev;  // (H, B)
    Mat<T> tanh_c;  // (H, B)
  };
  std::vector<Layer> layers;
};

template <typename T>
struct LstmSequenceCache {
  struct Layer {
    Mat<T> x;       // (in_l, T*B)     inputs of all steps, step t in columns [t*B, (t+1)*B)
    Mat<T> gates;   // (4H, T*B)       activated
    Mat<T> h;       // (H, (T+1)*B)    h_0 (initial) .. h_T
    Mat<T> c;       // (H, (T+1)*B)    c_0 (initial) .. c_T
    Mat<T> tanh_c;  // (H, T*B)
  };
  std::vector<Layer> layers;
  Index steps = 0, batch = 0;
};

template <typename T>
class Lstm {
 public:
  Lstm(ParamStore<T>& store, const std::string& name, Index input_size, Index hidden_size, Index num_layers);

  LstmState<T> zero_state(Index batch) const;

  Mat<T> step_forward(const Mat<T>& x, const LstmState<T>& prev, LstmState<T>& next,
                      LstmStepCache<T>* cache = nullptr) const;
  Mat<T> step_backward(const Mat<T>& dh_top, LstmState<T>& dstate, const LstmStepCache<T>& cache);

  // `init` empty = zeros. Returns the top layer's h for every step.
  std::vector<Mat<T>> forward(const std::vector<Mat<T>>& xs, const LstmState<T>& init,
                              LstmSequenceCache<T>* cache = nullptr,
                              LstmState<T>* final_state = nullptr) const;
  // dhs: dL/dh_top per step. dstate: in = dL/d(final state) (empty = zeros), out = dL/d(init).
  std::vector<Mat<T>> backward(const std::vector<Mat<T>>& dhs, LstmState<T>& dstate,
                               const LstmSequenceCache<T>& cache);

  Index input_size() const { return input_; }
  Index hidden_size() const { return hidden_; }
  Index num_layers() const { return static_cast<Index>(w_.size()); }
  const Param<T>& weight(Index layer) const {
    return w_.at(static_cast<std::size_t>(layer));
  }  // (4H, in_l + H)
  const Param<T>& bias(Index layer) const { return b_.at(static_cast<std::size_t>(layer)); }  // (4H, 1)

 private:
  Index layer_input(Index l) const { return l == 0 ? input_ : hidden_; }

  std::string name_;
  Index input_, hidden_;
  std::vector<Param<T>> w_;  // num_layers x (4H, in_l + H)
  std::vector<Param<T>> b_;  // num_layers x (4H, 1)
};

}  // namespace aben::nn
