#include "aben/features/feature_cache.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "aben/data/simulated_dataset.hpp"
#include "aben/nn/checkpoint.hpp"
#include "aben/vision/native_backbone.hpp"
#include "support/error_message.hpp"

namespace aben::features {
namespace {

using namespace aben::vision;  // the backbones the cache is built with

namespace fs = std::filesystem;

NativeCnnConfig small_cnn() {
  NativeCnnConfig cfg;
  cfg.stem_channels = 8;
  cfg.blocks = {{16, 2}, {16, 2}, {16, 2}};
  cfg.scene_size = 64;
  cfg.crop_size = 32;
  return cfg;
}

class FeatureCacheTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() / ("aben_feature_cache_" + std::to_string(::getpid())));
    data::SimulationConfig sim;
    sim.images = 4;
    sim.threads = 1;
    data::simulate_dataset(sim, *root_ / "data");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  void SetUp() override {
    ds_ = data::load_dataset(*root_ / "data");
    path_ = *root_ / (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".feat");
  }
  static fs::path* root_;
  data::Dataset ds_;
  fs::path path_;
};
fs::path* FeatureCacheTest::root_ = nullptr;

FeatureCacheOptions quiet() {
  FeatureCacheOptions o;
  o.progress = false;
  o.batch = 5;  // several backbone calls per data set
  return o;
}

TEST(FeatureCacheFileName, KeepsNativeIdsAndMakesDnnIdsOneFileName) {
  EXPECT_EQ(default_cache_file_name("native-cnn@942ce812be040138"),
            "features_native-cnn@942ce812be040138.bin");
  // An OpenCV DNN id holds the layer name, with '/', ':' and '!'.
  const std::string name =
      default_cache_file_name("dnn:resnet50.onnx:onnx_node!/layer4/layer4.0/relu_1/Relu@0a1b");
  EXPECT_EQ(name, "features_dnn_resnet50.onnx_onnx_node__layer4_layer4.0_relu_1_Relu@0a1b.bin");
  EXPECT_EQ(fs::path(name).filename().string(), name);
}

TEST_F(FeatureCacheTest, BuildMatchesDirectBackboneCallsAndRoundTrips) {
  NativeBackbone bb(small_cnn());
  const FeatureCache c = build_feature_cache(ds_, bb, quiet());
  ASSERT_EQ(c.size(), ds_.samples().size());
  ASSERT_GE(c.size(), 4u);
  EXPECT_EQ(c.image_ids.size(), 4u);
  EXPECT_EQ(c.scenes.cols(), 4 * bb.map_size(InputKind::kScene).pixels());
  for (std::size_t i = 0; i < c.size(); i += 3) {
    const auto& s = ds_.samples()[i];
    const cv::Mat rgb = bgr_to_rgb(ds_.load_image(s));
    const std::vector<Box> boxes{s.target_box, s.source_box};
    const Features f = bb.forward_crops(rgb, boxes);
    EXPECT_LT((c.target_of(i) - f.pooled.col(0)).norm(), 1e-4 * (1 + f.pooled.col(0).norm())) << s.id;
    EXPECT_LT((c.source_of(i) - f.pooled.col(1)).norm(), 1e-4 * (1 + f.pooled.col(1).norm())) << s.id;
    const Features sc = bb.forward(rgb, InputKind::kScene);
    EXPECT_LT((c.scene_of(i) - sc.map).norm(), 1e-4 * (1 + sc.map.norm())) << s.id;
  }
  write_feature_cache(c, path_);
  const FeatureCache r = read_feature_cache(path_);
  EXPECT_EQ(r.backbone_id, bb.id());
  EXPECT_EQ(r.data_hash, dataset_hash(ds_));
  EXPECT_EQ(r.sample_ids, c.sample_ids);
  EXPECT_EQ(r.sample_image, c.sample_image);
  EXPECT_EQ(r.target, c.target);
  EXPECT_EQ(r.source, c.source);
  EXPECT_EQ(r.scenes, c.scenes);
  EXPECT_EQ(r.index_of(c.sample_ids[2]), std::optional<std::size_t>(2));
  // Scene maps are stored once per image: samples of one image share it.
  std::size_t a = 0, b = 1;
  while (b < c.size() && c.sample_image[b] != c.sample_image[a]) ++b;
  ASSERT_LT(b, c.size());
  EXPECT_EQ(c.scene_of(a), c.scene_of(b));
}

TEST_F(FeatureCacheTest, ReusedWhenUnchangedRebuiltWhenBackboneOrDataChange) {
  NativeBackbone bb(small_cnn());
  const FeatureCache first = load_or_build(ds_, bb, path_, quiet());
  ASSERT_TRUE(fs::exists(path_));
  const auto stamp = fs::last_write_time(path_);
  const FeatureCache again = load_or_build(ds_, bb, path_, quiet());
  EXPECT_EQ(fs::last_write_time(path_), stamp);  // read, not rewritten
  EXPECT_EQ(again.target, first.target);

  // Another backbone (changed weights): recomputed, new id in the header, other features.
  bb.store().values()[3] += 1.0f;
  bb.refresh_id();
  const FeatureCache other = load_or_build(ds_, bb, path_, quiet());
  EXPECT_EQ(read_feature_cache_header(path_).backbone_id, bb.id());
  EXPECT_NE(other.target, first.target);

  // Changed data (an edit of the annotation file): recomputed with the new hash.
  const fs::path copy = path_.parent_path() / "data_copy";
  fs::copy(path_.parent_path() / "data", copy, fs::copy_options::recursive);
  { std::ofstream(copy / data::kAnnotationFile, std::ios::app) << "\n"; }
  const data::Dataset edited = data::load_dataset(copy);
  EXPECT_NE(dataset_hash(edited), dataset_hash(ds_));
  load_or_build(edited, bb, path_, quiet());
  EXPECT_EQ(read_feature_cache_header(path_).data_hash, dataset_hash(edited));
  fs::remove_all(copy);
}

TEST_F(FeatureCacheTest, OldFormatIsRebuiltAndOtherAbenFilesAreRefused) {
  NativeBackbone bb(small_cnn());
  std::ofstream(path_, std::ios::binary | std::ios::trunc) << "ABENFEAT" << std::string(64, '\0');
  EXPECT_THROW(read_feature_cache(path_), FeatureCacheError);
  const FeatureCache rebuilt = load_or_build(ds_, bb, path_, quiet());  // stale derived data: rebuilt
  EXPECT_EQ(read_feature_cache(path_).target, rebuilt.target);
  EXPECT_EQ(read_feature_cache_header(path_).sample_ids, rebuilt.sample_ids);

  // A model checkpoint is the same container but not a feature cache.
  nn::Checkpoint other;
  other.config = R"({"config": {}})";
  nn::write_checkpoint(path_.string(), other);
  try {
    read_feature_cache_header(path_);
    ADD_FAILURE() << "a checkpoint was read as a feature cache";
  } catch (const FeatureCacheError& e) {
    EXPECT_NE(std::string(e.what()).find("not an aben feature cache"), std::string::npos) << e.what();
  }
}

std::string error_of(const fs::path& p) {
  return test::error_message<FeatureCacheError>([&] { read_feature_cache(p); });
}

TEST_F(FeatureCacheTest, CorruptFilesGiveClearErrors) {
  NativeBackbone bb(small_cnn());
  write_feature_cache(build_feature_cache(ds_, bb, quiet()), path_);
  const auto size = fs::file_size(path_);
  const fs::path good = path_.string() + ".good";
  fs::copy_file(path_, good);

  {  // one flipped byte in the features
    std::fstream io(path_, std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(static_cast<std::streamoff>(size - 100));
    io.put('\x7f');
  }
  EXPECT_NE(error_of(path_).find("checksum"), std::string::npos) << error_of(path_);
  EXPECT_NE(error_of(path_).find(path_.filename().string()), std::string::npos);
  // load_or_build refuses it (no silent overwrite) ...
  EXPECT_THROW(load_or_build(ds_, bb, path_, quiet()), FeatureCacheError);
  // ... unless asked to rebuild.
  FeatureCacheOptions rebuild = quiet();
  rebuild.rebuild = true;
  load_or_build(ds_, bb, path_, rebuild);
  EXPECT_EQ(error_of(path_), "no error");

  fs::resize_file(path_, size / 2);
  EXPECT_NE(error_of(path_).find("truncated"), std::string::npos) << error_of(path_);
  EXPECT_THROW(load_or_build(ds_, bb, path_, quiet()), FeatureCacheError);  // header still readable
  fs::resize_file(path_, 10);
  EXPECT_NE(error_of(path_).find("truncated"), std::string::npos) << error_of(path_);
  EXPECT_THROW(load_or_build(ds_, bb, path_, quiet()), FeatureCacheError);
  std::ofstream(path_, std::ios::trunc) << "this is not a feature cache, just some text to fill it up";
  EXPECT_NE(error_of(path_).find("not an aben feature cache"), std::string::npos) << error_of(path_);
  EXPECT_THROW(load_or_build(ds_, bb, path_, quiet()), FeatureCacheError);
  fs::remove(good);
}

// Found while fuzzing the reader (tests/fuzz/fuzz_feature_cache.cpp): a header with a float for
// a size was cast to an integer (undefined for 1e30), and scene sizes whose product overflows made
// the reader's h * w * images overflow (UBSan fails this test without the fix). Both are corrupt.
TEST_F(FeatureCacheTest, HeaderSizesMustBeIntegersWhoseProductsFit) {
  NativeBackbone bb(small_cnn());
  write_feature_cache(build_feature_cache(ds_, bb, quiet()), path_);
  const nn::Checkpoint good = nn::read_checkpoint(path_.string());
  auto error_with = [&](const std::string& key, const nlohmann::json& value, const std::string& key2 = "",
                        const nlohmann::json& value2 = {}) {
    nn::Checkpoint ck = good;
    auto header = nlohmann::json::parse(ck.config);
    header[key] = value;
    if (!key2.empty()) header[key2] = value2;
    ck.config = header.dump();
    nn::write_checkpoint(path_.string(), ck);
    return error_of(path_) + " / " +
           test::error_message<FeatureCacheError>([&] { read_feature_cache_header(path_); });
  };
  for (const auto& [key, value] : std::vector<std::pair<std::string, nlohmann::json>>{
           {"channels", 1e30}, {"scene_h", 2.5}, {"version", -1}, {"sample_image", {0, 1e30}}}) {
    const std::string err = error_with(key, value);
    EXPECT_NE(err.find("corrupt header"), std::string::npos) << key << ": " << err;
    EXPECT_EQ(err.find("no error"), std::string::npos) << key << ": " << err;
  }
  const std::string huge = error_with("scene_h", std::int64_t{1} << 62, "scene_w", 4);
  EXPECT_NE(huge.find("too large"), std::string::npos) << huge;
  EXPECT_EQ(huge.find("no error"), std::string::npos) << huge;
}

}  // namespace
}  // namespace aben::features
