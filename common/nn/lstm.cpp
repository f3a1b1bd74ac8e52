#include "aben/nn/lstm.hpp"

#include "aben/nn/gemm.hpp"

namespace aben::nn {
namespace {

// Applies the gate non-linearities to pre-activations g (4H, B) in place and computes the cell.
template <typename T, typename G, typename C0, typename C1, typename TC, typename H1>
void cell_forward(Index hid, G&& g, const C0& c_prev, C1&& c, TC&& tc, H1&& h) {
  auto sig = [](auto&& blk) { blk = (T(1) / (T(1) + (-blk.array()).exp())).matrix(); };
  auto i = g.topRows(hid);
  auto f = g.middleRows(hid, hid);
  auto gg = g.middleRows(2 * hid, hid);
  auto o = g.bottomRows(hid);
  sig(i);
  sig(f);
  gg = gg.array().tanh().matrix();
  sig(o);
  c = (f.array() * c_prev.array() + i.array() * gg.array()).matrix();
  tc = c.array().tanh().matrix();
  h = (o.array() * tc.array()).matrix();
}

// From dh, dc_next (gradient flowing into c from later steps) computes the pre-activation
// gradient dg (4H, B) and the gradient w.r.t. c_prev (written to dc_prev).
template <typename T, typename Gates, typename CP, typename TC, typename DH, typename DC, typename DG,
          typename DCP>
void cell_backward(Index hid, const Gates& gates, const CP& c_prev, const TC& tc, const DH& dh,
                   const DC& dc_next, DG&& dg, DCP&& dc_prev) {
  const auto i = gates.topRows(hid).array();
  const auto f = gates.middleRows(hid, hid).array();
  const auto g = gates.middleRows(2 * hid, hid).array();
  const auto o = gates.bottomRows(hid).array();
  const auto t = tc.array();
  Mat<T> dc = (dc_next.array() + dh.array() * o * (T(1) - t * t)).matrix();
  dg.topRows(hid) = (dc.array() * g * i * (T(1) - i)).matrix();
  dg.middleRows(hid, hid) = (dc.array() * c_prev.array() * f * (T(1) - f)).matrix();
  dg.middleRows(2 * hid, hid) = (dc.array() * i * (T(1) - g * g)).matrix();
  dg.bottomRows(hid) = (dh.array() * t * o * (T(1) - o)).matrix();
  dc_prev = (dc.array() * f).matrix();
}

}  // namespace

template <typename T>
Lstm<T>::Lstm(ParamStore<T>& store, const std::string& name, Index input_size, Index hidden_size,
              Index num_layers)
    : name_(name), input_(input_size), hidden_(hidden_size) {
  require(input_size > 0 && hidden_size > 0 && num_layers > 0, "Lstm '" + name + "'",
          "sizes must be positive");
  for (Index l = 0; l < num_layers; ++l) {
    const std::string p = name + ".l" + std::to_string(l);
    w_.push_back(
        store.add(p + ".weight", 4 * hidden_, layer_input(l) + hidden_, Init::fan_in_uniform(hidden_)));
    b_.push_back(store.add(p + ".bias", 4 * hidden_, 1, Init::fan_in_uniform(hidden_)));
  }
}

template <typename T>
LstmState<T> Lstm<T>::zero_state(Index batch) const {
  LstmState<T> s;
  for (Index l = 0; l < num_layers(); ++l) {
    s.h.push_back(Mat<T>::Zero(hidden_, batch));
    s.c.push_back(Mat<T>::Zero(hidden_, batch));
  }
  return s;
}

template <typename T>
Mat<T> Lstm<T>::step_forward(const Mat<T>& x, const LstmState<T>& prev, LstmState<T>& next,
                             LstmStepCache<T>* cache) const {
  const std::string where = "Lstm '" + name_ + "' step_forward";
  require_shape(x, input_, -1, where + " input");
  const Index batch = x.cols(), hid = hidden_, layers = num_layers();
  const LstmState<T> zeros = prev.empty() ? zero_state(batch) : LstmState<T>{};
  const LstmState<T>& p = prev.empty() ? zeros : prev;
  require(static_cast<Index>(p.h.size()) == layers && static_cast<Index>(p.c.size()) == layers, where,
          "previous state has " + std::to_string(p.h.size()) + " layers, the LSTM " + std::to_string(layers));
  if (&next != &prev) {
    next.h.resize(static_cast<std::size_t>(layers));
    next.c.resize(static_cast<std::size_t>(layers));
  }
  if (cache) cache->layers.resize(static_cast<std::size_t>(layers));
  Mat<T> input = x;
  for (Index l = 0; l < layers; ++l) {
    const auto ls = static_cast<std::size_t>(l);
    const Index in = layer_input(l);
    require_shape(p.h[ls], hid, batch, where + " previous h of layer " + std::to_string(l));
    require_shape(p.c[ls], hid, batch, where + " previous c of layer " + std::to_string(l));
    Mat<T> xh(in + hid, batch);
    xh.topRows(in) = input;
    xh.bottomRows(hid) = p.h[ls];
    Mat<T> gates(4 * hid, batch);
    gemm<T>(w_[ls].value(), false, xh, false, gates);
    gates.colwise() += b_[ls].value().col(0);
    Mat<T> c(hid, batch), tc(hid, batch), h(hid, batch);
    cell_forward<T>(hid, gates, p.c[ls], c, tc, h);
    if (cache) {
      auto& cl = cache->layers[ls];
      cl.xh = std::move(xh);
      cl.gates = std::move(gates);
      cl.c_prev = p.c[ls];
      cl.tanh_c = std::move(tc);
    }
    input = h;
    next.h[ls] = std::move(h);
    next.c[ls] = std::move(c);
  }
  return input;
}

template <typename T>
Mat<T> Lstm<T>::step_backward(const Mat<T>& dh_top, LstmState<T>& dstate, const LstmStepCache<T>& cache) {
  const std::string where = "Lstm '" + name_ + "' step_backward";
  const Index layers = num_layers(), hid = hidden_;
  require(static_cast<Index>(cache.layers.size()) == layers, where, "cache is empty or from another LSTM");
  const Index batch = cache.layers[0].xh.cols();
  require_shape(dh_top, hid, batch, where + " dh_top");
  if (dstate.empty()) dstate = zero_state(batch);
  Mat<T> d_above = dh_top;
  for (Index l = layers - 1; l >= 0; --l) {
    const auto ls = static_cast<std::size_t>(l);
    const auto& cl = cache.layers[ls];
    const Index in = layer_input(l);
    const Mat<T> dh = dstate.h[ls] + d_above;
    Mat<T> dg(4 * hid, batch);
    Mat<T> dc_prev(hid, batch);
    cell_backward<T>(hid, cl.gates, cl.c_prev, cl.tanh_c, dh, dstate.c[ls], dg, dc_prev);
    gemm<T>(dg, false, cl.xh, true, w_[ls].grad(), T(1), T(1));
    b_[ls].grad().col(0) += dg.rowwise().sum();
    Mat<T> dxh(in + hid, batch);
    gemm<T>(w_[ls].value(), true, dg, false, dxh);
    dstate.h[ls] = dxh.bottomRows(hid);
    dstate.c[ls] = std::move(dc_prev);
    d_above = dxh.topRows(in);
  }
  return d_above;
}

template <typename T>
std::vector<Mat<T>> Lstm<T>::forward(const std::vector<Mat<T>>& xs, const LstmState<T>& init,
                                     LstmSequenceCache<T>* cache, LstmState<T>* final_state) const {
  const std::string where = "Lstm '" + name_ + "' forward";
  require(!xs.empty(), where, "empty input sequence");
  const Index steps = static_cast<Index>(xs.size()), batch = xs[0].cols(), hid = hidden_,
              layers = num_layers();
  const LstmState<T> zeros = init.empty() ? zero_state(batch) : LstmState<T>{};
  const LstmState<T>& s0 = init.empty() ? zeros : init;
  require(static_cast<Index>(s0.h.size()) == layers && static_cast<Index>(s0.c.size()) == layers, where,
          "initial state has " + std::to_string(s0.h.size()) + " layers, the LSTM " + std::to_string(layers));
  Mat<T> x(input_, steps * batch);
  for (Index t = 0; t < steps; ++t) {
    require_shape(xs[static_cast<std::size_t>(t)], input_, batch,
                  where + " input of step " + std::to_string(t));
    x.middleCols(t * batch, batch) = xs[static_cast<std::size_t>(t)];
  }
  LstmSequenceCache<T> local;
  LstmSequenceCache<T>& cc = cache ? *cache : local;
  cc.layers.resize(static_cast<std::size_t>(layers));
  cc.steps = steps;
  cc.batch = batch;
  if (final_state) {
    final_state->h.resize(static_cast<std::size_t>(layers));
    final_state->c.resize(static_cast<std::size_t>(layers));
  }
  for (Index l = 0; l < layers; ++l) {
    const auto ls = static_cast<std::size_t>(l);
    const Index in = layer_input(l);
    require_shape(s0.h[ls], hid, batch, where + " initial h of layer " + std::to_string(l));
    require_shape(s0.c[ls], hid, batch, where + " initial c of layer " + std::to_string(l));
    auto& cl = cc.layers[ls];
    cl.x = std::move(x);
    cl.gates.resize(4 * hid, steps * batch);
    cl.h.resize(hid, (steps + 1) * batch);
    cl.c.resize(hid, (steps + 1) * batch);
    cl.tanh_c.resize(hid, steps * batch);
    cl.h.leftCols(batch) = s0.h[ls];
    cl.c.leftCols(batch) = s0.c[ls];
    const auto w = w_[ls].value();
    gemm<T>(w.leftCols(in), false, cl.x, false, cl.gates);  // input part of all steps at once
    cl.gates.colwise() += b_[ls].value().col(0);
    for (Index t = 0; t < steps; ++t) {
      auto g = cl.gates.middleCols(t * batch, batch);
      gemm<T>(w.rightCols(hid), false, cl.h.middleCols(t * batch, batch), false, g, T(1), T(1));
      cell_forward<T>(hid, g, cl.c.middleCols(t * batch, batch), cl.c.middleCols((t + 1) * batch, batch),
                      cl.tanh_c.middleCols(t * batch, batch), cl.h.middleCols((t + 1) * batch, batch));
    }
    if (final_state) {
      final_state->h[ls] = cl.h.rightCols(batch);
      final_state->c[ls] = cl.c.rightCols(batch);
    }
    x = cl.h.rightCols(steps * batch);
    if (!cache) cl = {};
  }
  std::vector<Mat<T>> hs(static_cast<std::size_t>(steps));
  for (Index t = 0; t < steps; ++t) hs[static_cast<std::size_t>(t)] = x.middleCols(t * batch, batch);
  return hs;
}

template <typename T>
std::vector<Mat<T>> Lstm<T>::backward(const std::vector<Mat<T>>& dhs, LstmState<T>& dstate,
                                      const LstmSequenceCache<T>& cache) {
  const std::string where = "Lstm '" + name_ + "' backward";
  const Index layers = num_layers(), hid = hidden_, steps = cache.steps, batch = cache.batch;
  require(static_cast<Index>(cache.layers.size()) == layers && steps > 0, where,
          "cache is empty or from another LSTM");
  require(static_cast<Index>(dhs.size()) == steps, where,
          std::to_string(dhs.size()) + " output gradients for " + std::to_string(steps) + " steps");
  if (dstate.empty()) dstate = zero_state(batch);
  Mat<T> d_above(hid, steps * batch);
  for (Index t = 0; t < steps; ++t) {
    require_shape(dhs[static_cast<std::size_t>(t)], hid, batch, where + " dh of step " + std::to_string(t));
    d_above.middleCols(t * batch, batch) = dhs[static_cast<std::size_t>(t)];
  }
  for (Index l = layers - 1; l >= 0; --l) {
    const auto ls = static_cast<std::size_t>(l);
    const auto& cl = cache.layers[ls];
    const Index in = layer_input(l);
    const auto w = w_[ls].value();
    Mat<T> dg(4 * hid, steps * batch);
    Mat<T> dh_next = dstate.h[ls], dc_next = dstate.c[ls];
    Mat<T> dc_prev(hid, batch);
    for (Index t = steps - 1; t >= 0; --t) {
      const Mat<T> dh = d_above.middleCols(t * batch, batch) + dh_next;
      auto dgt = dg.middleCols(t * batch, batch);
      cell_backward<T>(hid, cl.gates.middleCols(t * batch, batch), cl.c.middleCols(t * batch, batch),
                       cl.tanh_c.middleCols(t * batch, batch), dh, dc_next, dgt, dc_prev);
      gemm<T>(w.rightCols(hid), true, dgt, false, dh_next);
      dc_next.swap(dc_prev);
    }
    dstate.h[ls] = std::move(dh_next);
    dstate.c[ls] = std::move(dc_next);
    auto gw = w_[ls].grad();
    gemm<T>(dg, false, cl.x, true, gw.leftCols(in), T(1), T(1));
    gemm<T>(dg, false, cl.h.leftCols(steps * batch), true, gw.rightCols(hid), T(1), T(1));
    b_[ls].grad().col(0) += dg.rowwise().sum();
    Mat<T> dx(in, steps * batch);
    gemm<T>(w.leftCols(in), true, dg, false, dx);
    d_above = std::move(dx);
  }
  std::vector<Mat<T>> dxs(static_cast<std::size_t>(steps));
  for (Index t = 0; t < steps; ++t) dxs[static_cast<std::size_t>(t)] = d_above.middleCols(t * batch, batch);
  return dxs;
}

template class Lstm<float>;
template class Lstm<double>;

}  // namespace aben::nn
