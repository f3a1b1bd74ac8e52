// Domain-level validation of every message type (no DDS).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "aben/msg/bounds.hpp"
#include "aben/msg/messages.hpp"
#include "support/expect_rejected.hpp"

namespace aben::msg {
namespace {

using test::expect_rejected;

FetchQuery good_query() {
  FetchQuery q;
  q.request_id = "run/0";
  q.run_id = "run";
  q.image = cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3));
  q.target = {1, 2, 10, 10};
  q.source = {0, 0, 64, 48};
  return q;
}

TEST(FetchQueryValidate, AcceptsBoxTouchingTheBorder) { EXPECT_NO_THROW(validate(good_query())); }

TEST(FetchQueryValidate, RejectsEachMalformedField) {
  auto q = good_query();
  q.request_id.clear();
  expect_rejected([&] { validate(q); }, "FetchQuery.request_id");
  q = good_query();
  q.image = cv::Mat();
  expect_rejected([&] { validate(q); }, "FetchQuery.image");
  q = good_query();
  q.image = cv::Mat(48, 64, CV_8UC1);
  expect_rejected([&] { validate(q); }, "FetchQuery.image");
  q = good_query();
  q.target.x = 60;  // 60 + 10 > 64
  expect_rejected([&] { validate(q); }, "FetchQuery.target");
  q = good_query();
  q.source.h = std::numeric_limits<float>::quiet_NaN();
  expect_rejected([&] { validate(q); }, "FetchQuery.source");
  q = good_query();
  q.target.w = 0;
  expect_rejected([&] { validate(q); }, "FetchQuery.target");
}

TEST(FetchQueryValidate, EveryStringAndSequenceIsBounded) {
  auto q = good_query();
  q.scene_graph_json.assign(bounds::kSceneGraph, ' ');
  EXPECT_NO_THROW(validate(q));  // at the bound
  q.scene_graph_json.push_back(' ');
  expect_rejected([&] { validate(q); }, "FetchQuery.scene_graph_json: has 1048577 bytes, at most 1048576");
  q = good_query();
  q.request_id.assign(bounds::kId + 1, 'x');
  expect_rejected([&] { validate(q); }, "FetchQuery.request_id: has 257 bytes");
  q = good_query();
  q.sample_id.assign(10 << 20, 'x');  // a 10 MB id
  expect_rejected([&] { validate(q); }, "FetchQuery.sample_id");
  q = good_query();
  q.references.assign(bounds::kReferences + 1, "a reference");
  expect_rejected([&] { validate(q); }, "FetchQuery.references: has 65 items");
  q = good_query();
  q.references = {std::string(bounds::kText + 1, 'w')};
  expect_rejected([&] { validate(q); }, "FetchQuery.references[]");
}

TEST(InstructionValidate, EveryStringAndSequenceIsBounded) {
  Instruction i;
  i.request_id = "run/2";
  i.run_id = "run";
  i.text = "bring me the cup";
  EXPECT_NO_THROW(validate(i));
  i.tokens.assign(bounds::kSteps + 1, "cup");
  expect_rejected([&] { validate(i); }, "Instruction.tokens: has 513 items");
  i.tokens.clear();
  i.text.assign(bounds::kText + 1, 'a');
  expect_rejected([&] { validate(i); }, "Instruction.text");
  i.text.clear();
  i.worker_id.assign(bounds::kId + 1, 'd');
  expect_rejected([&] { validate(i); }, "Instruction.worker_id");
  i.worker_id.clear();
  i.linguistic_attention = Eigen::MatrixXf::Zero(bounds::kSteps + 1, 1);
  expect_rejected([&] { validate(i); }, "Instruction.linguistic_attention: has 513 rows");
}

TEST(ComponentStatusAndRunControlValidate, StringsAreBounded) {
  ComponentStatus s;
  s.instance_id = "decoder#1";
  EXPECT_NO_THROW(validate(s));
  s.host.assign(bounds::kId + 1, 'h');
  expect_rejected([&] { validate(s); }, "ComponentStatus.host");
  RunControl r;
  r.run_id = "run";
  r.description.assign(bounds::kText + 1, 'd');
  expect_rejected([&] { validate(r); }, "RunControl.description");
}

TEST(PixelEncoding, ParsesAndPrints) {
  EXPECT_EQ(parse_pixel_encoding("rgb8"), PixelEncoding::kRgb8);
  EXPECT_EQ(parse_pixel_encoding("bgr8"), PixelEncoding::kBgr8);
  EXPECT_EQ(to_string(PixelEncoding::kBgr8), "bgr8");
  EXPECT_THROW(parse_pixel_encoding("mono8"), std::invalid_argument);
}

EncodedFeatures good_features() {
  EncodedFeatures f;
  f.request_id = "run/1";
  f.run_id = "run";
  f.image_width = 64;
  f.image_height = 48;
  f.target = {1, 1, 5, 5};
  f.source = {0, 0, 20, 20};
  f.x_rel = Eigen::VectorXf::Ones(kRelationFeatureCount);
  f.scene.height = 2;
  f.scene.width = 3;
  f.scene.values = Eigen::MatrixXf::Zero(4, 6);
  return f;
}

TEST(EncodedFeaturesValidate, RejectsEachMalformedField) {
  EXPECT_NO_THROW(validate(good_features()));
  auto f = good_features();
  f.x_rel = Eigen::VectorXf::Zero(14);
  expect_rejected([&] { validate(f); }, "EncodedFeatures.x_rel");
  f = good_features();
  f.x_rel(3) = std::numeric_limits<float>::infinity();
  expect_rejected([&] { validate(f); }, "EncodedFeatures.x_rel");
  f = good_features();
  f.scene.width = 4;  // 6 columns != 2*4
  expect_rejected([&] { validate(f); }, "EncodedFeatures.scene");
  f = good_features();
  f.target_feature = Eigen::VectorXf::Constant(3, std::nanf(""));
  expect_rejected([&] { validate(f); }, "EncodedFeatures.target_feature");
  f = good_features();
  f.source = {50, 40, 20, 20};
  expect_rejected([&] { validate(f); }, "EncodedFeatures.source");
  f = good_features();
  f.encode_ms = -1;
  expect_rejected([&] { validate(f); }, "EncodedFeatures.encode_ms");
}

TEST(InstructionValidate, RejectsEachMalformedField) {
  Instruction i;
  i.request_id = "run/2";
  i.run_id = "run";
  i.linguistic_attention = Eigen::MatrixXf::Constant(3, 4, 0.25f);
  EXPECT_NO_THROW(validate(i));
  i.linguistic_attention(1, 2) = std::nanf("");
  expect_rejected([&] { validate(i); }, "Instruction.linguistic_attention");
  i.linguistic_attention(1, 2) = 0;
  i.visual_attention.height = 7;
  i.visual_attention.width = 7;
  i.visual_attention.values = Eigen::MatrixXf::Zero(3, 48);
  expect_rejected([&] { validate(i); }, "Instruction.visual_attention");
  i.visual_attention.values = Eigen::MatrixXf::Zero(3, 49);
  EXPECT_NO_THROW(validate(i));
  i.log_prob = std::nanf("");
  expect_rejected([&] { validate(i); }, "Instruction.log_prob");
  i.log_prob = -std::numeric_limits<float>::infinity();  // an impossible output is allowed
  EXPECT_NO_THROW(validate(i));
  i.decode_ms = std::nan("");
  expect_rejected([&] { validate(i); }, "Instruction.decode_ms");
}

TEST(MetricReportValidate, RejectsEachMalformedField) {
  MetricReport r;
  r.run_id = "run";
  r.referential_success = 0.5;
  EXPECT_NO_THROW(validate(r));
  r.referential_success = 1.5;
  expect_rejected([&] { validate(r); }, "MetricReport.referential_success");
  r.referential_success.reset();
  r.bleu[2] = std::nan("");
  expect_rejected([&] { validate(r); }, "MetricReport.bleu_3");
  r.bleu[2] = 0;
  r.cider = -0.1;
  expect_rejected([&] { validate(r); }, "MetricReport.cider");
  r.cider = 0;
  r.run_id.clear();
  expect_rejected([&] { validate(r); }, "MetricReport.run_id");
}

TEST(ComponentStatusValidate, RejectsEachMalformedField) {
  ComponentStatus s;
  s.instance_id = "encoder#1";
  EXPECT_NO_THROW(validate(s));
  EXPECT_EQ(to_string(ComponentKind::kEncoder), "encoder");
  EXPECT_EQ(to_string(ComponentState::kDraining), "draining");
  s.mean_latency_ms = std::nan("");
  expect_rejected([&] { validate(s); }, "ComponentStatus.mean_latency_ms");
  s.mean_latency_ms = 0;
  s.instance_id.clear();
  expect_rejected([&] { validate(s); }, "ComponentStatus.instance_id");
}

TEST(RunIdValidate, AcceptsSafeIdsAndRejectsEmptyLongUnsafeAndDotIds) {
  EXPECT_NO_THROW(validate_run_id("pipeline-1797524617-32326", "run_id"));
  EXPECT_NO_THROW(validate_run_id("run_A.2", "run_id"));
  EXPECT_NO_THROW(validate_run_id(std::string(kMaxRunIdLength, 'r'), "run_id"));
  for (const std::string& bad :
       {std::string(), std::string("."), std::string(".."), std::string(300, 'r'), std::string("../x"),
        std::string("a/b"), std::string("run 1"), std::string("r\n")})
    expect_rejected([&] { validate_run_id(bad, "FetchQuery.run_id"); }, "FetchQuery.run_id");
  // Every message that carries a run id checks it.
  FetchQuery q = good_query();
  q.run_id = "..";
  expect_rejected([&] { validate(q); }, "FetchQuery.run_id");
  RunControl r;
  r.run_id = std::string(129, 'x');
  expect_rejected([&] { validate(r); }, "RunControl.run_id");
}

TEST(RunControlValidate, RejectsEmptyRunId) {
  RunControl r;
  expect_rejected([&] { validate(r); }, "RunControl.run_id");
  r.run_id = "run";
  EXPECT_NO_THROW(validate(r));
}

TEST(GridMaps, IndexesRowMajorWithinAMap) {
  GridMaps g;
  g.height = 2;
  g.width = 3;
  g.values = Eigen::MatrixXf::Zero(2, 6);
  g.at(1, 1, 2) = 5;
  EXPECT_EQ(g.values(1, 5), 5);
  EXPECT_EQ(g.maps(), 2);
}

}  // namespace
}  // namespace aben::msg
