// The VAB's 3x3 convolution two ways, in one run: im2col + one GEMM (Conv2d, the baseline) and
// Winograd F(m, 3) (Winograd3x3), at the model's channel widths and maps, forward and backward.
// A training pass transforms the weights once and maps the weight gradient back once for all its
// decoding steps; "prepare_ms" and "flush_ms" are those once-per-pass costs, "pass_ms" a pass of
// `steps` forward + backward calls each way. Prints one JSON document; times are the best of
// alternating rounds (the machine may be shared).
//
//   build/bin/nn_conv_bench [--quick]
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>

#include "aben/nn/conv.hpp"
#include "aben/nn/gemm.hpp"
#include "aben/nn/winograd.hpp"
#include "bench_util.hpp"

namespace {

using namespace aben::nn;

Mat<float> random(Index r, Index c, Rng& rng) {
  Mat<float> m(r, c);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.uniform(0, 1));
  return m;
}

struct Case {
  Index channels, h, w, batch;
};

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const double min_s = quick ? 0.05 : 0.4;
  const int rounds = quick ? 2 : 3;
  const Index steps = 16;  // decoding steps of a training pass (the paper preset's T)
  nlohmann::json out;
  out["benchmark"] = "nn_conv";
  out["load_average_1min_at_start"] = aben::bench::load_average();
  out["openblas_threads"] = gemm_threads();
  out["steps_per_pass"] = steps;
  Rng rng(11);
  const Case cases[] = {{512, 3, 3, 32}, {512, 7, 7, 32}, {128, 7, 7, 32},
                        {64, 3, 3, 32},  {512, 3, 3, 1},  {512, 7, 7, 1}};
  for (const Case& c : cases) {
    ParamStore<float> store(1);
    Conv2d<float> conv(store, "conv", c.channels, c.channels, 3, 1, 1);
    const Spatial map{c.h, c.w};
    const Mat<float> x = random(c.channels, map.pixels() * c.batch, rng);
    const Mat<float> dy = random(c.channels, map.pixels() * c.batch, rng);
    Conv2d<float>::Cache cache;
    conv.forward(x, map, &cache);
    Winograd3x3<float> wino(conv, map);
    double best[6] = {1e30, 1e30, 1e30, 1e30, 1e30, 1e30};
    for (int r = 0; r < rounds; ++r) {
      best[0] = std::min(best[0], aben::bench::time_call([&] { conv.forward(x, map, &cache); }, min_s).best);
      best[1] = std::min(best[1], aben::bench::time_call([&] { conv.backward(dy, cache); }, min_s).best);
      best[2] = std::min(best[2], aben::bench::time_call([&] { wino.forward(x); }, min_s).best);
      best[3] = std::min(best[3], aben::bench::time_call([&] { wino.backward(dy, x); }, min_s).best);
      best[4] =
          std::min(best[4], aben::bench::time_call([&] { Winograd3x3<float> w(conv, map); }, min_s).best);
      best[5] = std::min(best[5], aben::bench::time_call(
                                      [&] {
                                        wino.backward(dy, x);
                                        wino.flush_weight_grad();
                                      },
                                      min_s)
                                      .best);
    }
    const double im2col_pass = steps * (best[0] + best[1]);
    const double flush = std::max(0.0, best[5] - best[3]);  // timed after a backward, which sets it up
    const double wino_pass = steps * (best[2] + best[3]) + best[4] + flush;
    std::string name = "C";
    name += std::to_string(c.channels) + "_" + std::to_string(c.h) + "x" + std::to_string(c.w) + "_B" +
            std::to_string(c.batch);
    out["cases"].push_back({{"name", name},
                            {"tile", wino.tile()},
                            {"worth_it", Winograd3x3<float>::worth_it(conv, map, c.batch)},
                            {"im2col_forward_ms", best[0] * 1e3},
                            {"im2col_backward_ms", best[1] * 1e3},
                            {"winograd_forward_ms", best[2] * 1e3},
                            {"winograd_backward_ms", best[3] * 1e3},
                            {"winograd_prepare_ms", best[4] * 1e3},
                            {"winograd_flush_ms", flush * 1e3},
                            {"im2col_pass_ms", im2col_pass * 1e3},
                            {"winograd_pass_ms", wino_pass * 1e3},
                            {"winograd_vs_im2col_pass", wino_pass / im2col_pass}});
    std::cerr << name << ": pass im2col " << im2col_pass * 1e3 << " ms, winograd " << wino_pass * 1e3
              << " ms (" << wino_pass / im2col_pass << "x)\n";
  }
  out["load_average_1min_at_end"] = aben::bench::load_average();
  std::cout << out.dump(2) << std::endl;
  return 0;
}
