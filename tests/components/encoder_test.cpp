#include "encoder/encoder.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "aben/features/feature_cache.hpp"
#include "aben/vision/native_backbone.hpp"
#include "capture/capture.hpp"
#include "fixtures.hpp"

namespace aben::encoder {
namespace {

std::unique_ptr<vision::Backbone> tiny_backbone() {
  return vision::NativeBackbone::load(testing::tiny_model().backbone);
}

std::vector<msg::FetchQuery> train_queries(std::size_t n) {
  auto src = capture::make_dataset_source(testing::tiny_dataset(), "train", n);
  std::vector<msg::FetchQuery> out;
  while (auto it = src->next()) out.push_back(capture::make_query(*it, "enc", out.size(), 42));
  return out;
}

TEST(EncoderCore, ServedFeaturesEqualTheTrainingFeatureCache) {
  const auto ds = data::load_dataset(testing::tiny_dataset());
  auto backbone = tiny_backbone();
  features::FeatureCacheOptions fo;
  fo.progress = false;
  const auto cache = features::build_feature_cache(ds, *backbone, fo);
  EncoderCore core(tiny_backbone(), "encoder#t");
  const auto train = ds.samples(data::Split::kTrain);
  const auto queries = train_queries(4);
  ASSERT_EQ(queries.size(), 4u);
  for (std::size_t k = 0; k < queries.size(); ++k) {
    const auto f = core.process(queries[k]);
    const std::size_t i = *cache.index_of(train[k]->id);
    const Eigen::VectorXf t = cache.target_of(i), s = cache.source_of(i);
    EXPECT_LE((f.target_feature - t).norm(), 1e-5f * (1 + t.norm())) << train[k]->id;
    EXPECT_LE((f.source_feature - s).norm(), 1e-5f * (1 + s.norm()));
    const Eigen::MatrixXf map = cache.scene_of(i);
    ASSERT_EQ(f.scene.values.rows(), map.rows());
    ASSERT_EQ(f.scene.values.cols(), map.cols());
    EXPECT_LE((f.scene.values - map).norm(), 1e-5f * (1 + map.norm()));
    EXPECT_EQ(f.scene.height, cache.scene_size.h);
    // x_rel is raw (Eq. 2), exactly the data set's.
    const auto rel = ds.relation_features(*train[k]);
    for (int d = 0; d < 15; ++d) EXPECT_EQ(f.x_rel[d], rel[static_cast<std::size_t>(d)]);
    EXPECT_EQ(f.request_id, queries[k].request_id);
    EXPECT_EQ(f.capture_time_ns, 42);
    EXPECT_EQ(f.backbone_id, backbone->id());
    EXPECT_EQ(f.worker_id, "encoder#t");
    EXPECT_GE(f.encode_ms, 0.0);
    msg::validate(f);
  }
}

TEST(EncoderCore, BgrQueriesGiveTheSameFeatures) {
  EncoderCore core(tiny_backbone(), "e");
  auto q = train_queries(1).at(0);
  const auto a = core.process(q);
  cv::cvtColor(q.image, q.image, cv::COLOR_RGB2BGR);
  q.encoding = msg::PixelEncoding::kBgr8;
  const auto b = core.process(q);
  EXPECT_EQ(a.target_feature, b.target_feature);
  EXPECT_EQ(a.scene.values, b.scene.values);
}

TEST(EncoderCore, BadQueriesAreRejectedAndTheBatchGoesOn) {
  EncoderLimits limits;
  limits.max_side = 600;  // the simulated images are 640 wide
  EncoderCore strict(tiny_backbone(), "e", limits);
  auto qs = train_queries(2);
  EXPECT_THROW(strict.process(qs[0]), std::invalid_argument);

  EncoderCore core(tiny_backbone(), "e");
  qs[0].target.x = static_cast<float>(qs[0].image.cols);  // leaves the image
  const auto r = core.process_batch(qs);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_FALSE(r[0].output);
  EXPECT_NE(r[0].error.find("FetchQuery.target"), std::string::npos) << r[0].error;
  ASSERT_TRUE(r[1].output);
  EXPECT_EQ(r[1].output->request_id, qs[1].request_id);
}

}  // namespace
}  // namespace aben::encoder
