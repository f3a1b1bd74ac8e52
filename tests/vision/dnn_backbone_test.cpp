// The OpenCV DNN backbone on a tiny Darknet model that the test writes itself (.cfg text and
// the .weights binary: int32 major, minor, revision, uint64 seen, then per convolutional layer
// float32 biases[filters] and weights[filters][channels][ky][kx]); outputs are checked against a
// hand computation of the two convolutions.
#include "aben/vision/dnn_backbone.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>

#include "aben/nn/rng.hpp"

namespace aben::vision {
namespace {

namespace fs = std::filesystem;

struct TinyDarknet {
  fs::path dir, cfg, weights;
  std::vector<float> b0, w0, b1, w1;  // conv0: 2 filters 3x3 over 3 channels; conv1: 4 filters 1x1 over 2
};

TinyDarknet write_tiny_darknet(const std::string& tag) {
  TinyDarknet t;
  t.dir = fs::temp_directory_path() / ("aben_dnn_" + tag + "_" + std::to_string(::getpid()));
  fs::create_directories(t.dir);
  t.cfg = t.dir / "tiny.cfg";
  t.weights = t.dir / "tiny.weights";
  std::ofstream(t.cfg) << "[net]\nbatch=1\nwidth=8\nheight=8\nchannels=3\n\n"
                          "[convolutional]\nfilters=2\nsize=3\nstride=1\npad=1\nactivation=leaky\n\n"
                          "[convolutional]\nfilters=4\nsize=1\nstride=1\npad=0\nactivation=linear\n";
  nn::Rng rng(3);
  auto fill = [&](std::vector<float>& v, std::size_t n) {
    v.resize(n);
    for (auto& x : v) x = static_cast<float>(rng.uniform(-1, 1));
  };
  fill(t.b0, 2);
  fill(t.w0, 2 * 3 * 3 * 3);
  fill(t.b1, 4);
  fill(t.w1, 4 * 2);
  std::ofstream w(t.weights, std::ios::binary);
  const std::int32_t header[3] = {0, 2, 0};
  const std::uint64_t seen = 0;
  w.write(reinterpret_cast<const char*>(header), sizeof header);
  w.write(reinterpret_cast<const char*>(&seen), sizeof seen);
  for (const auto* v : {&t.b0, &t.w0, &t.b1, &t.w1})
    w.write(reinterpret_cast<const char*>(v->data()),
            static_cast<std::streamsize>(v->size() * sizeof(float)));
  return t;
}

// Hand computation: conv0 (3x3, pad 1) + leaky ReLU (0.1), then conv1 (1x1). x[c][y][x] is the
// normalised input in the model's channel order. Returns out[g][y*W + x].
std::vector<std::vector<double>> reference(const TinyDarknet& t, const std::vector<std::vector<double>>& x,
                                           int h, int w) {
  std::vector<std::vector<double>> y0(2, std::vector<double>(static_cast<std::size_t>(h * w)));
  for (int f = 0; f < 2; ++f)
    for (int yy = 0; yy < h; ++yy)
      for (int xx = 0; xx < w; ++xx) {
        double s = t.b0[f];
        for (int c = 0; c < 3; ++c)
          for (int ky = 0; ky < 3; ++ky)
            for (int kx = 0; kx < 3; ++kx) {
              const int iy = yy + ky - 1, ix = xx + kx - 1;
              if (iy < 0 || ix < 0 || iy >= h || ix >= w) continue;
              s += t.w0[((f * 3 + c) * 3 + ky) * 3 + kx] * x[c][iy * w + ix];
            }
        y0[f][yy * w + xx] = s > 0 ? s : 0.1 * s;
      }
  std::vector<std::vector<double>> y1(4, std::vector<double>(static_cast<std::size_t>(h * w)));
  for (int g = 0; g < 4; ++g)
    for (int p = 0; p < h * w; ++p) y1[g][p] = t.b1[g] + t.w1[g * 2] * y0[0][p] + t.w1[g * 2 + 1] * y0[1][p];
  return y1;
}

cv::Mat random_image(int h, int w, std::uint64_t seed) {
  cv::Mat img(h, w, CV_8UC3);
  cv::RNG r(seed);
  r.fill(img, cv::RNG::UNIFORM, 0, 256);
  return img;
}

std::vector<std::vector<double>> normalised(const cv::Mat& rgb, const Normalization& n, bool bgr) {
  std::vector<std::vector<double>> x(3, std::vector<double>(static_cast<std::size_t>(rgb.rows * rgb.cols)));
  for (int c = 0; c < 3; ++c) {
    const int src = bgr ? 2 - c : c;
    for (int y = 0; y < rgb.rows; ++y)
      for (int xx = 0; xx < rgb.cols; ++xx)
        x[c][y * rgb.cols + xx] = (rgb.at<cv::Vec3b>(y, xx)[src] / 255.0 - n.mean[src]) / n.std[src];
  }
  return x;
}

// Expects the first sample's map in `f` to be `ref` (the hand computation), pixel by pixel.
void expect_first_map_near(const Features& f, const std::vector<std::vector<double>>& ref) {
  for (int g = 0; g < 4; ++g)
    for (std::size_t p = 0; p < ref[g].size(); ++p)
      EXPECT_NEAR(f.map(g, static_cast<nn::Index>(p)), ref[g][p], 1e-4) << "channel " << g << " pixel " << p;
}

TEST(DnnBackbone, DarknetOutputMatchesHandComputation) {
  const TinyDarknet t = write_tiny_darknet("hand");
  const DnnBackboneConfig cfg{
      .model = t.weights, .config = t.cfg, .layer = "conv_1", .scene_size = 8, .crop_size = 6};
  DnnBackbone bb(cfg);
  EXPECT_EQ(bb.channels(), 4);
  EXPECT_EQ(bb.map_size(InputKind::kScene), (nn::Spatial{8, 8}));
  EXPECT_EQ(bb.map_size(InputKind::kCrop), (nn::Spatial{6, 6}));
  EXPECT_NE(bb.id().find("tiny.weights:conv_1@"), std::string::npos) << bb.id();

  // Two scene images at the input size (no resampling), batched.
  const std::vector<cv::Mat> imgs{random_image(8, 8, 1), random_image(8, 8, 2)};
  const Features f = bb.forward(imgs, InputKind::kScene);
  ASSERT_EQ(f.map.rows(), 4);
  ASSERT_EQ(f.map.cols(), 2 * 64);
  for (int b = 0; b < 2; ++b) {
    const auto ref = reference(t, normalised(imgs[b], cfg.norm, false), 8, 8);
    for (int g = 0; g < 4; ++g) {
      double mean = 0;
      for (int p = 0; p < 64; ++p) {
        EXPECT_NEAR(f.map(g, b * 64 + p), ref[g][p], 1e-4)
            << "sample " << b << " channel " << g << " pixel " << p;
        mean += ref[g][p] / 64;
      }
      EXPECT_NEAR(f.pooled(g, b), mean, 1e-4);
    }
  }
  // A crop of a bigger image at the crop size.
  const cv::Mat big = random_image(20, 30, 3);
  const Box box{4, 5, 6, 6};
  const Features c = bb.forward_crops(big, std::vector<Box>{box}, "target_box");
  expect_first_map_near(c, reference(t, normalised(big(cv::Rect(4, 5, 6, 6)), cfg.norm, false), 6, 6));
  fs::remove_all(t.dir);
}

TEST(DnnBackbone, BgrModelsGetSwappedChannels) {
  const TinyDarknet t = write_tiny_darknet("bgr");
  DnnBackboneConfig cfg{.model = t.weights,
                        .config = t.cfg,
                        .layer = "",  // the network's output, conv_1
                        .scene_size = 8,
                        .crop_size = 8,
                        .norm = Normalization{{0.1f, 0.5f, 0.9f}, {0.2f, 0.3f, 0.4f}},
                        .bgr_input = true};
  DnnBackbone bb(cfg);
  const cv::Mat img = random_image(8, 8, 4);
  expect_first_map_near(bb.forward(img, InputKind::kScene),
                        reference(t, normalised(img, cfg.norm, true), 8, 8));
  cfg.bgr_input = false;
  EXPECT_NE(DnnBackbone(cfg).id(), bb.id());
  fs::remove_all(t.dir);
}

TEST(DnnBackbone, ErrorsNameTheFileOrLayer) {
  const TinyDarknet t = write_tiny_darknet("err");
  DnnBackboneConfig cfg{.model = t.weights, .config = t.cfg, .layer = "layer3"};
  try {
    DnnBackbone bb(cfg);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no layer 'layer3'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("conv_0"), std::string::npos) << e.what();
  }
  cfg.layer.clear();
  cfg.model = t.dir / "missing.onnx";
  cfg.config.clear();
  try {
    DnnBackbone bb(cfg);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.onnx"), std::string::npos) << e.what();
  }
  std::ofstream(t.dir / "garbage.onnx") << "not a protobuf";
  cfg.model = t.dir / "garbage.onnx";
  try {
    DnnBackbone bb(cfg);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("garbage.onnx"), std::string::npos) << e.what();
  }
  fs::remove_all(t.dir);
}

}  // namespace
}  // namespace aben::vision
