#include "aben/vision/native_cnn.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "aben/nn/gradcheck.hpp"
#include "aben/nn/rng.hpp"
#include "aben/vision/native_backbone.hpp"

namespace aben::vision {
namespace {

using nn::Index;
using nn::Mat;
using nn::Spatial;

Mat<double> random_mat(Index rows, Index cols, nn::Rng& rng) {
  Mat<double> m(rows, cols);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = rng.uniform(-1, 1);
  return m;
}

double project(const Mat<double>& y, const Mat<double>& r) { return (y.array() * r.array()).sum(); }

TEST(NativeCnn, ForwardShapesGiveSevenBySevenScene) {
  nn::ParamStore<float> store(3);
  NativeCnnConfig cfg;
  NativeCnn<float> cnn(store, "bb", cfg);
  EXPECT_EQ(cfg.stride(), 16);
  EXPECT_EQ(cnn.output_size({112, 112}), (Spatial{7, 7}));
  EXPECT_EQ(cnn.output_size({64, 64}), (Spatial{4, 4}));
  nn::Rng rng(1);
  Mat<float> x(3, 64 * 64 * 2);
  for (Index i = 0; i < x.size(); ++i) x.data()[i] = static_cast<float>(rng.uniform(-1, 1));
  const Mat<float> y = cnn.forward(x, {64, 64}, false);
  EXPECT_EQ(y.rows(), 128);
  EXPECT_EQ(y.cols(), 16 * 2);
  EXPECT_TRUE(y.allFinite());
  EXPECT_GE(y.minCoeff(), 0.f);  // ends in a ReLU
  EXPECT_THROW(cnn.forward(Mat<float>(4, 64 * 64), {64, 64}, false), std::invalid_argument);
}

TEST(NativeCnn, ConfigValidationAndJsonRoundTrip) {
  NativeCnnConfig cfg;
  cfg.blocks = {{16, 2}, {24, 1}};
  cfg.crop_size = 32;
  EXPECT_EQ(NativeCnnConfig::from_json(cfg.to_json()), cfg);
  NativeCnnConfig bad = cfg;
  bad.blocks[1].stride = 3;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = cfg;
  bad.crop_size = 2;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

// Checks the gradient that backward accumulated in the parameter `name` of `store`.
void expect_param_gradient_matches(const std::function<double()>& loss, nn::ParamStore<double>& store,
                                   const std::string& name, const nn::GradCheckOptions& opt) {
  auto p = store.find(name);
  const Mat<double> analytic = p.grad();
  auto res = nn::check_gradient(loss, p.value(), analytic, opt);
  EXPECT_TRUE(res.ok()) << name << ": " << res.describe();
}

// Gradient check of one residual block in double precision, training-mode BN, with the
// projection shortcut (stride 2, channel change) and with the identity shortcut.
void check_block(Index in_c, Index out_c, Index stride) {
  nn::ParamStore<double> store(11);
  ResidualBlock<double> block(store, "blk", in_c, out_c, stride);
  EXPECT_EQ(block.has_projection(), stride != 1 || in_c != out_c);
  nn::Rng rng(5);
  // Give BN non-trivial gamma/beta so their gradients are not symmetric.
  for (const auto& e : store.entries())
    if (e.trainable && e.name.find(".bn") != std::string::npos) {
      auto v = store.find(e.name).value();
      for (Index i = 0; i < v.size(); ++i) v.data()[i] = rng.uniform(0.5, 1.5);
    }
  const Spatial in{5, 6};
  const Index batch = 2;
  Mat<double> x = random_mat(in_c, in.pixels() * batch, rng);
  const Spatial out = block.output_size(in);
  const Mat<double> r = random_mat(out_c, out.pixels() * batch, rng);
  auto loss = [&] { return project(block.forward(x, in, true), r); };

  store.zero_grad();
  typename ResidualBlock<double>::Cache cache;
  block.forward(x, in, true, &cache);
  const Mat<double> dx = block.backward(r, cache);

  const nn::GradCheckOptions opt{.max_entries = 120};
  auto rx = nn::check_gradient(loss, x, dx, opt);
  EXPECT_TRUE(rx.ok()) << "dx: " << rx.describe();
  for (const std::string name : {"blk.conv1.weight", "blk.conv2.weight", "blk.bn1.weight", "blk.bn2.bias"})
    expect_param_gradient_matches(loss, store, name, opt);
  if (block.has_projection()) expect_param_gradient_matches(loss, store, "blk.proj.weight", opt);
}

TEST(NativeCnn, ResidualBlockGradientWithProjection) { check_block(3, 4, 2); }
TEST(NativeCnn, ResidualBlockGradientWithIdentityShortcut) { check_block(4, 4, 1); }

TEST(NativeCnn, WholeNetworkInputGradient) {
  nn::ParamStore<double> store(2);
  NativeCnnConfig cfg;
  cfg.stem_channels = 3;
  cfg.blocks = {{4, 2}, {4, 1}};
  cfg.scene_size = cfg.crop_size = 8;
  NativeCnn<double> cnn(store, "bb", cfg);
  nn::Rng rng(9);
  const Spatial in{8, 8};
  Mat<double> x = random_mat(3, in.pixels() * 2, rng);
  const Mat<double> r = random_mat(4, cnn.output_size(in).pixels() * 2, rng);
  auto loss = [&] { return project(cnn.forward(x, in, true), r); };
  typename NativeCnn<double>::Cache cache;
  cnn.forward(x, in, true, &cache);
  const Mat<double> dx = cnn.backward(r, cache);
  const nn::GradCheckOptions opt{.max_entries = 100};
  auto res = nn::check_gradient(loss, x, dx, opt);
  EXPECT_TRUE(res.ok()) << res.describe();
  expect_param_gradient_matches(loss, store, "bb.stem.conv.weight", opt);
}

TEST(NativeBackbone, PooledIsMeanOfMapAndIdFollowsWeights) {
  NativeCnnConfig cfg;
  cfg.stem_channels = 8;
  cfg.blocks = {{16, 2}, {16, 2}, {16, 2}};
  NativeBackbone bb(cfg);
  EXPECT_EQ(bb.channels(), 16);
  EXPECT_EQ(bb.map_size(InputKind::kScene), (Spatial{7, 7}));
  EXPECT_EQ(bb.map_size(InputKind::kCrop), (Spatial{4, 4}));
  cv::Mat img(50, 80, CV_8UC3);
  cv::randu(img, 0, 255);
  bb.set_max_batch(2);  // chunked batches must equal one-by-one calls
  const std::vector<cv::Mat> imgs{img, img(cv::Rect(0, 0, 40, 40)).clone(), img};
  const Features f = bb.forward(imgs, InputKind::kScene);
  ASSERT_EQ(f.map.cols(), 49 * 3);
  ASSERT_EQ(f.pooled.cols(), 3);
  for (Index b = 0; b < 3; ++b) EXPECT_LT((f.pooled.col(b) - f.map_of(b).rowwise().mean()).norm(), 1e-5);
  const Features one = bb.forward(imgs[1], InputKind::kScene);
  EXPECT_LT((one.map - f.map_of(1)).norm(), 1e-4 * (1 + one.map.norm()));
  const std::vector<Box> boxes{{0, 0, 30, 20}, {10, 10, 60, 39}};
  const Features crops = bb.forward_crops(img, boxes, "target_box");
  EXPECT_EQ(crops.size, (Spatial{4, 4}));
  EXPECT_EQ(crops.pooled.cols(), 2);

  const std::string id = bb.id();
  EXPECT_EQ(id.rfind("native-cnn@", 0), 0u) << id;
  EXPECT_EQ(NativeBackbone(cfg).id(), id);  // same seed, same weights
  bb.store().values()[0] += 0.5f;
  bb.refresh_id();
  EXPECT_NE(bb.id(), id);
}

}  // namespace
}  // namespace aben::vision
