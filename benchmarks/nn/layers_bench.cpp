// aben_nn's layers at ABEN's sizes with each gemm() backend, in one run: OpenBLAS (the
// baseline), Eigen on one thread, Eigen split over both cores. Eigen's backends are its own
// kernels only when built with ABEN_EIGEN_USE_BLAS=OFF (see "eigen_native" in the output).
// Prints one JSON document; time is the best of repeated calls (the machine is shared).
//
//   OPENBLAS_CORETYPE=Haswell build-nn/bin/nn_layers_bench [--quick]
#include <cstdio>
#include <cstring>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>

#include "aben/nn/conv.hpp"
#include "aben/nn/gemm.hpp"
#include "aben/nn/linear.hpp"
#include "aben/nn/lstm.hpp"
#include "bench_util.hpp"

namespace {

using namespace aben::nn;

Mat<float> random(Index r, Index c, Rng& rng) {
  Mat<float> m(r, c);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.uniform(-1, 1));
  return m;
}

const GemmBackend kBackends[] = {GemmBackend::kBlas, GemmBackend::kEigen, GemmBackend::kEigenSplit,
                                 GemmBackend::kAuto};

// Times fn under every backend, alternating backends over rounds; the first is the baseline.
nlohmann::json measure(const std::string& name, double flops, const std::function<void()>& fn, double min_s) {
  double best[4] = {1e30, 1e30, 1e30, 1e30};
  for (int round = 0; round < 4; ++round)
    for (int b = 0; b < 4; ++b) {
      set_gemm_backend(kBackends[b]);
      best[b] = std::min(best[b], aben::bench::time_call(fn, min_s / 4).best);
    }
  set_gemm_backend(GemmBackend::kAuto);
  nlohmann::json row{{"name", name}, {"gflop_per_call", flops * 1e-9}};
  std::fprintf(stderr, "%-42s", name.c_str());
  for (int b = 0; b < 4; ++b) {
    row[gemm_backend_name(kBackends[b])] = {
        {"best_ms", best[b] * 1e3}, {"gflops", flops / best[b] * 1e-9}, {"vs_openblas", best[0] / best[b]}};
    std::fprintf(stderr, "  %s %8.3f ms %6.1f GF/s", gemm_backend_name(kBackends[b]), best[b] * 1e3,
                 flops / best[b] * 1e-9);
  }
  std::fprintf(stderr, "\n");
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const double min_s = quick ? 0.05 : 0.6;
  const Index B = 32, E = 768;
  nlohmann::json out;
  out["benchmark"] = "nn_layers";
  out["eigen_native"] = eigen_kernels_are_native();
  out["load_average_1min_at_start"] = aben::bench::load_average();
  out["openblas_threads"] = gemm_threads();
  Rng rng(7);

  for (Index H : {Index{256}, Index{768}}) {
    ParamStore<float> store(1);
    Lstm<float> lstm(store, "lstm", E, H, 3);
    const Mat<float> x = random(E, B, rng);
    LstmState<float> s = lstm.zero_state(B), next;
    LstmStepCache<float> cache;
    double flops = 0;
    for (Index l = 0; l < 3; ++l) flops += 2.0 * 4 * H * ((l == 0 ? E : H) + H) * B;
    std::string tag = "H";  // appended: GCC 12 warns falsely on "H" + std::string (PR 105651)
    tag += std::to_string(H) + "_E768_B32";
    out["layers"].push_back(measure(
        "lstm3_step_forward_" + tag, flops, [&] { lstm.step_forward(x, s, next, &cache); }, min_s));
    const Mat<float> dh = random(H, B, rng);
    out["layers"].push_back(measure(
        "lstm3_step_forward_backward_" + tag, 3 * flops,
        [&] {
          lstm.step_forward(x, s, next, &cache);
          LstmState<float> d;
          lstm.step_backward(dh, d, cache);
        },
        min_s));
  }

  for (Index C : {Index{128}, Index{512}}) {
    ParamStore<float> store(1);
    Conv2d<float> conv(store, "conv", C, C, 3, 1, 1);
    const Spatial in{7, 7};
    const Mat<float> x = random(C, 49 * B, rng);
    Conv2d<float>::Cache cache;
    const double flops = 2.0 * C * 9 * C * 49 * B;
    std::string tag = "C";  // appended: GCC 12 warns falsely on "C" + std::string (PR 105651)
    tag += std::to_string(C) + "_7x7_B32";
    out["layers"].push_back(measure(
        "conv3x3_forward_" + tag, flops, [&] { conv.forward(x, in, &cache); }, min_s));
    const Mat<float> dy = random(C, 49 * B, rng);
    conv.forward(x, in, &cache);
    out["layers"].push_back(measure(
        "conv3x3_backward_" + tag, 2 * flops, [&] { conv.backward(dy, cache); }, min_s));
    Mat<float> cols;
    out["im2col_best_ms"][tag] =
        aben::bench::time_call([&] { im2col(x, C, in, 3, 3, 1, 1, 1, in, cols); }, min_s).best * 1e3;
  }

  {
    ParamStore<float> store(1);
    Linear<float> fc(store, "vocab", 768, 1000);
    const Mat<float> x = random(768, B, rng);
    Linear<float>::Cache cache;
    const double flops = 2.0 * 1000 * 768 * B;
    out["layers"].push_back(measure(
        "linear_vocab_forward_V1000_H768_B32", flops, [&] { fc.forward(x, &cache); }, min_s));
    const Mat<float> dy = random(1000, B, rng);
    out["layers"].push_back(measure(
        "linear_vocab_backward_V1000_H768_B32", 2 * flops, [&] { fc.backward(dy, cache); }, min_s));
  }
  out["load_average_1min_at_end"] = aben::bench::load_average();
  std::cout << out.dump(2) << std::endl;
  return 0;
}
