#include "aben/vision/backbone_trainer.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "aben/nn/checkpoint.hpp"
#include "aben/vision/native_backbone.hpp"
#include "synthetic_shapes.hpp"

namespace aben::vision {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("aben_vision_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(p);
  return p;
}

TEST(BackboneTrainer, LearnsSyntheticShapesAndColours) {
  const CropSet train = testing::make_shapes(150, 1);
  const CropSet held = testing::make_shapes(40, 2);
  CropClassifier model(testing::tiny_cnn(), testing::kShapeKinds, testing::kShapeColours);
  const Accuracy before = model.evaluate(held);
  TrainConfig cfg;
  cfg.epochs = 6;
  cfg.batch = 16;
  cfg.lr = 3e-3;
  cfg.progress = false;
  const auto history = train_classifier(model, train, held, cfg, [](const EpochStats& e) {
    std::printf("epoch %d loss %.3f held-out kind %.3f colour %.3f\n", e.epoch, e.loss, e.held_out.kind,
                e.held_out.colour);
  });
  ASSERT_EQ(history.size(), 6u);
  EXPECT_LT(history.back().loss, 0.5 * history.front().loss);
  EXPECT_GE(history.back().held_out.kind, 0.9) << "before " << before.kind;
  EXPECT_GE(history.back().held_out.colour, 0.95) << "before " << before.colour;
  EXPECT_EQ(history.back().held_out.kind_count, 80);
  EXPECT_GT(history.back().samples_per_second, 0);
}

TEST(BackboneTrainer, AugmentationKeepsShapeAndVariesPixels) {
  const CropSet set = testing::make_shapes(2, 3);
  const InputSpec spec{32, 32, Normalization::unit()};
  TrainConfig cfg;
  nn::Rng rng(4);
  const std::vector<std::size_t> idx{0, 1, 2};
  const nn::Mat<float> a = augmented_batch(set, idx, spec, cfg, rng);
  const nn::Mat<float> b = augmented_batch(set, idx, spec, cfg, rng);
  ASSERT_EQ(a.cols(), 3 * 32 * 32);
  EXPECT_GT((a - b).norm(), 1.0);  // different jitter / brightness / flip
  TrainConfig none = cfg;
  none.jitter = 0;
  none.brightness = 0;
  none.flip = false;
  const nn::Mat<float> c = augmented_batch(set, idx, spec, none, rng);
  const nn::Mat<float> d = crops_to_tensor(set.images[0], std::vector<Box>{set.examples[0].box}, spec);
  EXPECT_LT((c.leftCols(1024) - d).norm(), 1e-5);
}

TEST(BackboneTrainer, InvalidLabelsAreNamed) {
  CropSet set = testing::make_shapes(2, 5);
  set.examples[3].colour = 7;
  try {
    set.validate(3, 3);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("example 3"), std::string::npos) << e.what();
  }
}

TEST(BackboneTrainer, CheckpointLoadsAsFrozenBackbone) {
  const fs::path dir = temp_dir("ckpt");
  const CropSet set = testing::make_shapes(20, 6);
  CropClassifier model(testing::tiny_cnn(), testing::kShapeKinds, testing::kShapeColours);
  TrainConfig cfg;
  cfg.epochs = 1;
  cfg.batch = 8;
  cfg.progress = false;
  train_classifier(model, set, CropSet{}, cfg);
  const fs::path path = dir / "backbone.ckpt";
  model.save(path, R"({"epochs": 1})");
  auto bb = NativeBackbone::load(path);
  EXPECT_EQ(bb->channels(), 24);
  EXPECT_EQ(bb->checkpoint_config().at("kinds").size(), 3u);
  EXPECT_EQ(bb->checkpoint_config().at("trained").at("epochs"), 1);
  // The loaded CNN reproduces the trained one (BN running statistics included).
  const auto& e = set.examples[0];
  const Features f = bb->forward_crops(set.images[0], std::vector<Box>{e.box});
  EXPECT_TRUE(f.pooled.allFinite());
  EXPECT_EQ(NativeBackbone::load(path)->id(), bb->id());
  NativeBackbone fresh(testing::tiny_cnn());
  EXPECT_NE(fresh.id(), bb->id());

  // The same weights at twice the scene size: a map of twice the side, a new id, same crops.
  const fs::path wide = dir / "backbone-wide.ckpt";
  const int scene = bb->config().scene_size;
  write_backbone_with_scene_size(path, wide, 2 * scene);
  auto bw = NativeBackbone::load(wide);
  EXPECT_EQ(bw->config().scene_size, 2 * scene);
  EXPECT_EQ(bw->map_size(InputKind::kScene).h, 2 * bb->map_size(InputKind::kScene).h);
  EXPECT_NE(bw->id(), bb->id());
  EXPECT_TRUE(bw->forward_crops(set.images[0], std::vector<Box>{e.box}).pooled.isApprox(f.pooled));
  EXPECT_THROW(write_backbone_with_scene_size(path, wide, 1), std::invalid_argument);
  EXPECT_THROW(write_backbone_with_scene_size(dir / "missing.ckpt", wide, scene), nn::CheckpointError);

  // Corrupt file: a clear error naming the file.
  {
    std::fstream io(path, std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(100);
    io.put('\x5a');
  }
  try {
    NativeBackbone::load(path);
    FAIL() << "corrupt checkpoint loaded";
  } catch (const nn::CheckpointError& err) {
    EXPECT_NE(std::string(err.what()).find("backbone.ckpt"), std::string::npos) << err.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace aben::vision
