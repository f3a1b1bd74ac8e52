// ABEN training step and greedy decoding at the shapes of the PyTorch 1.13 reference
// (../shared/reference/torch_aben; benchmarks/compare_pytorch.sh runs both sides in one run):
// batch 32, 16 steps, vocabulary 1,000, 7x7x512 scene map, 512-d target and source features, for
// the `paper` preset (H = E = G = 768, C = 512) and H = E = G = 256, C = 128 (both with the paper's
// 2x2 pooling of the map; `--no-pool` for the unpooled 7x7 map). In the same run, as baselines:
// one 3x3 VAB convolution forward + backward through nn::Conv2d (x 4 layers x 16 steps = the VAB
// convolution share of a step) and a raw sgemm at that convolution's shape (GFLOP/s the machine
// gives this process now). Prints one JSON document; times are best and median of repeated runs.
//
// --decode-only times only the decoding of one sample, greedy and beam 5 (profiling);
// --precision bf16 decodes from bf16 copies of the weights (model::DecodePrecision).
//
//   OPENBLAS_CORETYPE=Haswell build/bin/model_bench [--quick] [--decode-only] [--no-pool]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aben/model/aben.hpp"
#include "aben/nn/adam.hpp"
#include "aben/nn/conv.hpp"
#include "aben/nn/gemm.hpp"
#include "bench_util.hpp"

namespace {

using namespace aben;
using model::AbenBatch;
using model::AbenConfig;
using nn::Index;
using nn::Mat;

using bench::Timing;

// At most 100 timed calls: a training step at the paper's sizes takes seconds.
Timing time_call(const std::function<void()>& fn, double min_seconds, int min_reps) {
  return bench::time_call(fn, min_seconds, min_reps, 100);
}

nlohmann::json to_json(const Timing& t) {
  return {{"best_s", t.best}, {"median_s", t.median}, {"cpu_best_s", t.cpu_best}, {"reps", t.reps}};
}

Mat<float> random(Index r, Index c, nn::Rng& rng) {
  Mat<float> m(r, c);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.uniform(-1, 1));
  return m;
}

// Multiply-add FLOPs of the GEMMs of one forward step (x3 for forward + both backward products).
double forward_step_flops(const AbenConfig& c, Index b) {
  const double B = static_cast<double>(b), H = static_cast<double>(c.hidden),
               E = static_cast<double>(c.embed);
  const double G = static_cast<double>(c.gen_hidden), C = static_cast<double>(c.vab_channels);
  const double Cm = static_cast<double>(c.map_channels), V = static_cast<double>(c.vocab_size);
  const double N = static_cast<double>(c.context);
  const double P = static_cast<double>(c.vab_map_h() * c.vab_map_w());
  double f = 0;
  f += H * Cm * B;                                                           // P(h)
  f += C * 9 * Cm * P * B + 3 * C * 9 * C * P * B;                           // 4 VAB 3x3 convolutions
  f += C * P * B + C * V * B + Cm * H * B;                                   // attention 1x1, P_v, v_k
  f += 4 * H * (E + H + H) * B + (c.lstm_layers - 1) * 4 * H * (2 * H) * B;  // LSTM
  f += 3 * H * 3 * H * N * B + H * N * B + N * H * V * B;                    // LAB
  f += (H + N * H) * G * B + G * G * B + G * V * B;                          // generation
  return 2 * f;
}

nlohmann::json bench_config(const std::string& name, AbenConfig c, bool quick, bool decode_only,
                            model::DecodePrecision precision) {
  const Index B = 32, steps = 16;
  c.target_dim = c.source_dim = 512;
  c.map_channels = 512;
  c.map_h = c.map_w = 7;
  c.vocab_size = 1000;
  c.max_length = steps - 1;  // greedy: 15 ids + the step that would emit EOS = 16 steps
  nn::ParamStore<float> store(1);
  model::Aben<float> net(c, store);
  nn::Adam<float> adam(store);
  nn::Rng rng(7);
  AbenBatch<float> batch;
  batch.target = random(c.target_dim, B, rng);
  batch.source = random(c.source_dim, B, rng);
  batch.relation = random(model::kRelationDim, B, rng);
  batch.scene = random(c.map_channels, 49 * B, rng).cwiseAbs();  // post-ReLU backbone map
  for (Index i = 0; i < B; ++i) {
    std::vector<int> t;
    for (Index s = 0; s < steps - 1; ++s) t.push_back(5 + static_cast<int>(rng.below(995)));
    batch.tokens.push_back(t);
  }
  const double min_s = quick ? 0.5 : 6.0;
  const int min_reps = quick ? 1 : 3;
  nn::Rng train_rng(1);
  Timing train, forward;
  if (!decode_only) {
    train = time_call(
        [&] {
          store.zero_grad();
          net.forward_backward(batch, {}, train_rng);
          nn::clip_grad_norm(store, 1.0);
          adam.step();
        },
        min_s, min_reps);
    forward = time_call([&] { net.evaluate(batch); }, quick ? 0.3 : 2.0, min_reps);
  }

  // Greedy decoding of one sample for exactly 16 steps: EOS is made impossible.
  store.find("aben.gen.out.bias").value()(c.eos_id, 0) = -1e9f;
  net.set_decode_precision(precision);
  AbenBatch<float> one;
  one.target = batch.target.col(0);
  one.source = batch.source.col(0);
  one.relation = batch.relation.col(0);
  one.scene = batch.scene.leftCols(49);
  std::size_t decoded = 0;
  const Timing decode =
      time_call([&] { decoded = net.generate(one, {}).at(0).ids.size(); }, quick ? 0.3 : 2.0, quick ? 3 : 10);
  nlohmann::json j;
  j["config"] = name;
  j["decode_precision"] = model::decode_precision_name(precision);
  j["hidden"] = c.hidden;
  j["vab_channels"] = c.vab_channels;
  j["vab_avg_pool"] = c.vab_avg_pool;
  j["greedy_decode_1_sample"] = to_json(decode);
  j["greedy_decode_1_sample"]["steps"] = decoded + 1;
  model::DecodeOptions beam5;
  beam5.beam_width = 5;
  const Timing beam = time_call([&] { net.generate(one, beam5); }, quick ? 0.3 : 2.0, min_reps);
  j["beam5_decode_1_sample"] = to_json(beam);
  if (decode_only) return j;
  const Timing decode_batch = time_call([&] { net.generate(batch, {}); }, quick ? 0.3 : 2.0, min_reps);

  // Baselines in the same run: one VAB 3x3 convolution (nn::Conv2d) forward + backward, and a raw
  // sgemm at its im2col shape.
  const Index P = c.vab_map_h() * c.vab_map_w();
  nn::ParamStore<float> cs(2);
  nn::Conv2d<float> conv(cs, "bench.conv", c.vab_channels, c.vab_channels, 3, 1, 1);
  const Mat<float> x = random(c.vab_channels, P * B, rng);
  const Timing conv_t = time_call(
      [&] {
        nn::Conv2d<float>::Cache cache;
        const Mat<float> y = conv.forward(x, {c.vab_map_h(), c.vab_map_w()}, &cache);
        conv.backward(y, cache);
      },
      quick ? 0.2 : 1.0, 5);
  const Mat<float> wa = random(c.vab_channels, 9 * c.vab_channels, rng),
                   cols = random(9 * c.vab_channels, P * B, rng);
  Mat<float> out(c.vab_channels, P * B);
  const Timing gemm_t =
      time_call([&] { nn::gemm<float>(wa, false, cols, false, out); }, quick ? 0.2 : 1.0, 10);
  const double gemm_flops = 2.0 * static_cast<double>(c.vab_channels) * 9 * c.vab_channels * P * B;
  const double step_flops = 3 * forward_step_flops(c, B) * steps;

  j["vab_pixels"] = P;
  j["parameters"] = store.trainable_count();
  j["train_step"] = to_json(train);
  j["train_step"]["gemm_gflop"] = step_flops * 1e-9;
  j["train_step"]["achieved_gflops"] = step_flops * 1e-9 / train.best;
  j["evaluate_forward_batch32"] = to_json(forward);
  j["greedy_decode_batch32"] = to_json(decode_batch);
  j["baseline_vab_conv3x3_fwd_bwd"] = to_json(conv_t);
  j["baseline_vab_conv3x3_fwd_bwd"]["share_of_train_step_x4x16"] = conv_t.best * 4 * steps / train.best;
  j["baseline_sgemm_conv_shape"] = to_json(gemm_t);
  j["baseline_sgemm_conv_shape"]["gflops"] = gemm_flops * 1e-9 / gemm_t.best;
  j["train_step"]["share_of_sgemm_gflops"] = (step_flops / train.best) / (gemm_flops / gemm_t.best);
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false, pool = true, decode_only = false;
  std::string only;
  model::DecodePrecision precision = model::DecodePrecision::kFp32;
  int custom_h = 0, custom_c = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0)
      quick = true;
    else if (std::strcmp(argv[i], "--decode-only") == 0)
      decode_only = true;
    else if (std::strcmp(argv[i], "--no-pool") == 0)
      pool = false;
    else if (std::strcmp(argv[i], "--precision") == 0 && i + 1 < argc)
      precision = model::parse_decode_precision(argv[++i]);
    else if (std::strcmp(argv[i], "--only") == 0 && i + 1 < argc)
      only = argv[++i];
    else if (std::strcmp(argv[i], "--custom") == 0 && i + 2 < argc) {
      custom_h = std::stoi(argv[++i]);
      custom_c = std::stoi(argv[++i]);
    } else {
      std::cerr << "usage: model_bench [--quick] [--decode-only] [--no-pool] [--only paper|H256_C128|cpu] "
                   "[--custom H C] [--precision fp32|bf16]\n";
      return 2;
    }
  }
  nlohmann::json out;
  out["benchmark"] = "model";
  out["load_average_1min_before"] = bench::load_average();
  out["gemm_threads"] = nn::gemm_threads();
  out["gemm_backend"] = nn::eigen_kernels_chosen() ? "eigen" : "openblas";
  AbenConfig paper = AbenConfig::preset("paper");
  paper.vab_avg_pool = pool;
  AbenConfig small = AbenConfig::preset("cpu");
  small.hidden = small.embed = small.gen_hidden = 256;
  small.vab_channels = 128;
  small.vab_avg_pool = pool;
  // The PyTorch side is measured beside this one, in the same run: benchmarks/compare_pytorch.sh.
  const bool defaults = only.empty() && custom_h == 0;  // --custom alone runs only the custom sizes
  if (defaults || only == "paper")
    out["results"].push_back(bench_config("paper", paper, quick, decode_only, precision));
  if (defaults || only == "H256_C128")
    out["results"].push_back(bench_config("H256_C128", small, quick, decode_only, precision));
  if (only == "cpu")
    out["results"].push_back(bench_config("cpu", AbenConfig::preset("cpu"), quick, decode_only, precision));
  if (custom_h > 0) {
    AbenConfig c = AbenConfig::preset("cpu");
    c.hidden = c.embed = c.gen_hidden = custom_h;
    c.vab_channels = custom_c;
    c.vab_avg_pool = pool;
    out["results"].push_back(bench_config("custom", c, quick, decode_only, precision));
  }
  out["load_average_1min_after"] = bench::load_average();
  std::cout << out.dump(2) << std::endl;
  return 0;
}
