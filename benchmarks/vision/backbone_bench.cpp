// Full backbone forwards: the native CNN (default config, 128 channels) on scenes (112x112 ->
// 7x7) and crops (64x64 -> 4x4) at batch 1 and 32, with time per call and GFLOP/s. Baselines
// measured in the same run:
//   * gemm: one nn::gemm of the CNN's largest convolution (block0.conv2 at batch 32 crops), the
//     throughput the layers could reach if im2col, BN and ReLU were free;
//   * opencv_dnn: OpenCV's DNN engine (cv::dnn, its own im2col-free kernels and threads) on a
//     Darknet model with the same convolutions (conv-BN-ReLU, projection convs as a parallel
//     branch; no residual additions), written by this program with random weights.
// With --onnx FILE --layer NAME (e.g. tools/export_resnet50.py's ResNet-50), also the encoder's
// work per query for both backbones, measured in the same run: one 640x480 RGB image through the
// Backbone interface as aben-encoder runs it (the target and source crops in one call, then the
// scene; preprocessing included), as queries/s and images/s.
// Prints one JSON document with the CPU's name; times are the best of repeated calls (the
// machine is shared), the median beside them.
//
//   build/bin/vision_backbone_bench [--quick] [--onnx resnet50.onnx --layer onnx_node!/...]
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/dnn.hpp>
#include <vector>

#include "aben/nn/gemm.hpp"
#include "aben/nn/rng.hpp"
#include "aben/vision/dnn_backbone.hpp"
#include "aben/vision/native_backbone.hpp"
#include "bench_util.hpp"

namespace {

using namespace aben;
using namespace aben::vision;

using bench::cpu_name;
using bench::load_average;
using bench::Timing;

// At least 3 and at most 100 timed calls.
Timing time_call(const std::function<void()>& fn, double min_seconds) {
  return bench::time_call(fn, min_seconds, 3, 100);
}

// One aben-encoder query on `backbone`: target and source crops, then the scene.
nlohmann::json time_encoder_query(Backbone& backbone, double min_seconds) {
  cv::Mat rgb(480, 640, CV_8UC3);
  cv::randu(rgb, cv::Scalar::all(0), cv::Scalar::all(255));
  const std::vector<Box> boxes{{250, 180, 60, 80}, {100, 150, 400, 250}};
  const Timing t = time_call(
      [&] {
        backbone.forward_crops(rgb, boxes);
        backbone.forward(rgb, InputKind::kScene);
      },
      min_seconds);
  return {{"backbone", backbone.id()},
          {"channels", backbone.channels()},
          {"scene_input", backbone.input_spec(InputKind::kScene).width},
          {"crop_input", backbone.input_spec(InputKind::kCrop).width},
          {"query_ms", 1e3 * t.best},
          {"query_median_ms", 1e3 * t.median},
          {"queries_per_s", 1 / t.best},
          {"images_per_s", 3 / t.best}};
}

// A Darknet cfg + weights with the native CNN's convolutions (BN folded by OpenCV at load).
std::filesystem::path write_darknet(const NativeCnnConfig& cfg, int size, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  std::ofstream c(dir / "native.cfg");
  std::ofstream w(dir / "native.weights", std::ios::binary);
  const std::int32_t header[3] = {0, 2, 0};
  const std::uint64_t seen = 0;
  w.write(reinterpret_cast<const char*>(header), sizeof header);
  w.write(reinterpret_cast<const char*>(&seen), sizeof seen);
  nn::Rng rng(1);
  auto conv = [&](int in_c, int out_c, int k, int stride, const char* act) {
    c << "[convolutional]\nbatch_normalize=1\nfilters=" << out_c << "\nsize=" << k << "\nstride=" << stride
      << "\npad=" << (k > 1 ? 1 : 0) << "\nactivation=" << act << "\n\n";
    std::vector<float> v(static_cast<std::size_t>(out_c) * (4 + static_cast<std::size_t>(in_c * k * k)));
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(rng.uniform(0.1, 0.5));
    w.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(float)));
  };
  c << "[net]\nbatch=1\nwidth=" << size << "\nheight=" << size << "\nchannels=3\n\n";
  conv(3, static_cast<int>(cfg.stem_channels), 3, 2, "relu");
  int in_c = static_cast<int>(cfg.stem_channels);
  for (const auto& b : cfg.blocks) {
    const int out_c = static_cast<int>(b.channels);
    conv(in_c, out_c, 3, static_cast<int>(b.stride), "relu");
    conv(out_c, out_c, 3, 1, "linear");
    if (b.stride != 1 || in_c != out_c) {
      c << "[route]\nlayers=-3\n\n";  // back to the block input: the projection branch
      conv(in_c, out_c, 1, static_cast<int>(b.stride), "linear");
    }
    in_c = out_c;
  }
  return dir;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  std::string onnx, layer;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      quick = true;
    } else if (std::strcmp(argv[i], "--onnx") == 0 && i + 1 < argc) {
      onnx = argv[++i];
    } else if (std::strcmp(argv[i], "--layer") == 0 && i + 1 < argc) {
      layer = argv[++i];
    } else {
      std::cerr << "usage: vision_backbone_bench [--quick] [--onnx FILE --layer NAME]\n";
      return 2;
    }
  }
  const double min_s = quick ? 0.1 : 1.0;
  nn::set_gemm_threads(2);
  NativeBackbone bb;  // default config
  nlohmann::json out;
  out["cpu"] = cpu_name();
  out["load_average_start"] = load_average();
  out["config"] = bb.config().to_json();
  out["backbone_id"] = bb.id();
  const auto dir =
      std::filesystem::temp_directory_path() / ("aben_vision_bench_" + std::to_string(::getpid()));
  nlohmann::json rows = nlohmann::json::array();
  nn::Rng rng(2);
  for (InputKind kind : {InputKind::kScene, InputKind::kCrop}) {
    const InputSpec spec = bb.input_spec(kind);
    const auto net_dir = write_darknet(bb.config(), spec.width, dir / input_kind_name(kind));
    cv::dnn::Net net =
        cv::dnn::readNet((net_dir / "native.weights").string(), (net_dir / "native.cfg").string());
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    for (int batch : {1, 32}) {
      nn::Mat<float> x(3, static_cast<nn::Index>(spec.width) * spec.height * batch);
      for (nn::Index i = 0; i < x.size(); ++i) x.data()[i] = static_cast<float>(rng.uniform(-1, 1));
      const double flops = bb.flops(kind) * batch;
      const Timing t = time_call([&] { bb.forward_tensor(x, kind); }, min_s);
      const int sizes[4] = {batch, 3, spec.height, spec.width};
      cv::Mat blob(4, sizes, CV_32F, x.data());
      const Timing d = time_call(
          [&] {
            net.setInput(blob);
            net.forward();
          },
          min_s);
      rows.push_back({{"input", input_kind_name(kind)},
                      {"size", spec.width},
                      {"batch", batch},
                      {"gflop_per_call", flops / 1e9},
                      {"native_ms", 1e3 * t.best},
                      {"native_median_ms", 1e3 * t.median},
                      {"native_gflops", flops / t.best / 1e9},
                      {"native_images_per_s", batch / t.best},
                      {"opencv_dnn_ms", 1e3 * d.best},
                      {"opencv_dnn_gflops", flops / d.best / 1e9},
                      {"native_over_opencv_time", t.best / d.best}});
      std::cerr << rows.back().dump() << "\n";
    }
  }
  out["forward"] = rows;
  {
    // block0.conv2 at batch 32 crops: C_out 64, k*k*C_in 576, columns 16*16*32.
    const nn::Index m = 64, k = 576, n = 16 * 16 * 32;
    nn::Mat<float> a = nn::Mat<float>::Random(m, k), b = nn::Mat<float>::Random(k, n), c(m, n);
    const Timing g = time_call([&] { nn::gemm<float>(a, false, b, false, c); }, min_s);
    out["gemm_baseline"] = {{"shape", "64 x 576 x 8192 (block0.conv2, 32 crops)"},
                            {"ms", 1e3 * g.best},
                            {"gflops", 2.0 * m * k * n / g.best / 1e9}};
  }
  if (!onnx.empty()) {
    // Alternating rounds, so that a slow minute of the shared machine hits both backbones.
    DnnBackboneConfig dc;
    dc.model = onnx;
    dc.layer = layer;
    DnnBackbone dnn(dc);
    Backbone* backbones[2] = {&bb, &dnn};
    nlohmann::json best[2];
    for (int round = 0; round < (quick ? 1 : 3); ++round) {
      for (int i = 0; i < 2; ++i) {
        nlohmann::json r = time_encoder_query(*backbones[i], min_s);
        if (best[i].is_null() || r["query_ms"].get<double>() < best[i]["query_ms"].get<double>()) best[i] = r;
      }
    }
    out["encoder_query"] = {
        {"native", best[0]},
        {"onnx", best[1]},
        {"onnx_over_native_time", best[1]["query_ms"].get<double>() / best[0]["query_ms"].get<double>()}};
  }
  out["load_average_end"] = load_average();
  std::filesystem::remove_all(dir);
  std::cout << out.dump(2) << "\n";
  return 0;
}
