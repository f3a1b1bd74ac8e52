// aben_nn's layers at ABEN's sizes, each against the bare GEMM of its main shape measured in the
// same run through the same nn::gemm (so the ratio is the layer's own overhead: gate maths,
// im2col / col2im, bias, copies). Prints one JSON document.
//
//   OPENBLAS_CORETYPE=Haswell build-nn/bin/nn_layers_bench [--quick]
#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstring>
#include <iostream>

#include "bench_util.hpp"
#include "nn/conv.hpp"
#include "nn/gemm.hpp"
#include "nn/linear.hpp"
#include "nn/lstm.hpp"

namespace {

using namespace aben::nn;
using aben::bench::time_call;

Mat<float> random(Index r, Index c, Rng& rng) {
  Mat<float> m(r, c);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.uniform(-1, 1));
  return m;
}

double gemm_seconds(Index m, Index n, Index k, double min_s) {
  Rng rng(1);
  const Mat<float> a = random(m, k, rng), b = random(k, n, rng);
  Mat<float> c(m, n);
  return time_call([&] { gemm<float>(a, false, b, false, c); }, min_s).best;
}

nlohmann::json row(const std::string& name, double flops, double t, double t_gemm_equiv) {
  std::fprintf(stderr, "%-44s %9.3f ms  %7.1f GFLOP/s  (%.2f of bare GEMM)\n", name.c_str(), t * 1e3,
               flops / t * 1e-9, t_gemm_equiv / t);
  return {{"name", name},
          {"best_ms", t * 1e3},
          {"gflops", flops / t * 1e-9},
          {"bare_gemm_gflops", flops / t_gemm_equiv * 1e-9},
          {"vs_bare_gemm", t_gemm_equiv / t}};
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const double min_s = quick ? 0.05 : 0.5;
  const Index B = 32, E = 768;
  nlohmann::json out;
  out["benchmark"] = "nn_layers";
  out["load_average_1min_at_start"] = aben::bench::load_average();
  out["gemm_threads"] = gemm_threads();
  Rng rng(7);

  for (Index H : {Index{256}, Index{768}}) {
    ParamStore<float> store(1);
    Lstm<float> lstm(store, "lstm", E, H, 3);
    const Mat<float> x = random(E, B, rng);
    LstmState<float> s = lstm.zero_state(B), next;
    LstmStepCache<float> cache;
    double flops = 0;
    double t_bare = 0;
    for (Index l = 0; l < 3; ++l) {
      const Index in = l == 0 ? E : H;
      flops += 2.0 * 4 * H * (in + H) * B;
      t_bare += gemm_seconds(4 * H, B, in + H, min_s / 3);
    }
    const std::string tag = "H" + std::to_string(H);
    const double t_f = time_call([&] { lstm.step_forward(x, s, next, &cache); }, min_s).best;
    out["layers"].push_back(row("lstm3_step_forward_" + tag + "_B32", flops, t_f, t_bare));
    const Mat<float> dh = random(H, B, rng);
    const double t_fb = time_call(
                            [&] {
                              lstm.step_forward(x, s, next, &cache);
                              LstmState<float> d;
                              lstm.step_backward(dh, d, cache);
                            },
                            min_s)
                            .best;
    out["layers"].push_back(row("lstm3_step_forward_backward_" + tag + "_B32", 3 * flops, t_fb, 3 * t_bare));
  }

  for (Index C : {Index{128}, Index{512}}) {
    ParamStore<float> store(1);
    Conv2d<float> conv(store, "conv", C, C, 3, 1, 1);
    const Spatial in{7, 7};
    const Mat<float> x = random(C, 49 * B, rng);
    Conv2d<float>::Cache cache;
    const double flops = 2.0 * C * 9 * C * 49 * B;
    const double t_bare = gemm_seconds(C, 49 * B, 9 * C, min_s);
    const std::string tag = "C" + std::to_string(C);
    const double t_f = time_call([&] { conv.forward(x, in, &cache); }, min_s).best;
    out["layers"].push_back(row("conv3x3_forward_" + tag + "_7x7_B32", flops, t_f, t_bare));
    const Mat<float> dy = random(C, 49 * B, rng);
    conv.forward(x, in, &cache);
    const double t_b = time_call([&] { conv.backward(dy, cache); }, min_s).best;
    out["layers"].push_back(row("conv3x3_backward_" + tag + "_7x7_B32", 2 * flops, t_b, 2 * t_bare));
    Mat<float> cols;
    const double t_im2col = time_call([&] { im2col(x, C, in, 3, 3, 1, 1, 1, in, cols); }, min_s).best;
    out["im2col_ms"][tag] = t_im2col * 1e3;
  }

  {
    ParamStore<float> store(1);
    Linear<float> fc(store, "vocab", 768, 1000);
    const Mat<float> x = random(768, B, rng);
    Linear<float>::Cache cache;
    const double flops = 2.0 * 1000 * 768 * B;
    const double t_bare = gemm_seconds(1000, B, 768, min_s);
    const double t_f = time_call([&] { fc.forward(x, &cache); }, min_s).best;
    out["layers"].push_back(row("linear_vocab_forward_V1000_H768_B32", flops, t_f, t_bare));
    const Mat<float> dy = random(1000, B, rng);
    const double t_b = time_call([&] { fc.backward(dy, cache); }, min_s).best;
    out["layers"].push_back(row("linear_vocab_backward_V1000_H768_B32", 2 * flops, t_b, 2 * t_bare));
  }
  out["load_average_1min_at_end"] = aben::bench::load_average();
  std::cout << out.dump(2) << std::endl;
  return 0;
}
