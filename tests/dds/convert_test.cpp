// to_msg / from_msg: a round trip of every IDL type, the wire layout of images and
// matrices, and every malformed raw sample rejected with the field named.
#include "aben/dds/convert.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "sample_messages.hpp"

namespace aben::dds {
namespace {

using test::expect_rejected;
using test::expect_same;

TEST(ConvertRoundTrip, FetchQueryByteExact) {
  for (std::uint64_t seq : {0u, 1u}) {  // rgb8 and bgr8
    const auto q = test::make_query(seq);
    auto raw = to_msg(q);
    EXPECT_EQ(raw->image.data._length, 64u * 48u * 3u);
    EXPECT_STREQ(raw->image.encoding, seq ? "bgr8" : "rgb8");
    expect_same(q, from_msg(*raw));
  }
}

TEST(ConvertRoundTrip, FetchQueryFromImageView) {
  auto q = test::make_query(3, 64, 48);
  cv::Mat big(100, 120, CV_8UC3);
  cv::randu(big, cv::Scalar::all(0), cv::Scalar::all(256));
  q.image = big(cv::Rect(10, 20, 64, 48));  // not continuous
  ASSERT_FALSE(q.image.isContinuous());
  const auto back = from_msg(*to_msg(q));
  EXPECT_TRUE(test::same_bytes(q.image, back.image));
  // Wire layout: row-major, interleaved, no padding.
  auto raw = to_msg(q);
  const cv::Vec3b px = q.image.at<cv::Vec3b>(5, 7);
  const std::size_t at = (5 * 64 + 7) * 3;
  EXPECT_EQ(raw->image.data._buffer[at + 0], px[0]);
  EXPECT_EQ(raw->image.data._buffer[at + 2], px[2]);
}

TEST(ConvertRoundTrip, FetchQueryWithoutReferences) {
  auto q = test::make_query(4);
  q.references.clear();
  q.scene_graph_json.clear();
  expect_same(q, from_msg(*to_msg(q)));
}

TEST(ConvertRoundTrip, EncodedFeaturesExactFloats) {
  const auto f = test::make_features(5);
  auto raw = to_msg(f);
  // Row-major grids on the wire: element (k, y, x) at (k * h + y) * w + x.
  EXPECT_EQ(raw->scene.data._buffer[(3 * 7 + 2) * 5 + 4], f.scene.at(3, 2, 4));
  expect_same(f, from_msg(*raw));
}

TEST(ConvertRoundTrip, EncodedFeaturesEmptySceneMap) {
  auto f = test::make_features(6);
  f.scene = msg::GridMaps{};
  expect_same(f, from_msg(*to_msg(f)));
}

TEST(ConvertRoundTrip, InstructionExactFloats) {
  const auto i = test::make_instruction(7);
  auto raw = to_msg(i);
  EXPECT_EQ(raw->linguistic_attention.rows, 10u);
  EXPECT_EQ(raw->linguistic_attention.cols, 3u);
  EXPECT_EQ(raw->linguistic_attention.data._buffer[4 * 3 + 1], i.linguistic_attention(4, 1));  // row-major
  expect_same(i, from_msg(*raw));
}

TEST(ConvertRoundTrip, MetricReportWithAndWithoutReferentialSuccess) {
  for (bool referential : {true, false}) {
    const auto r = test::make_report(referential);
    auto raw = to_msg(r);
    EXPECT_EQ(raw->referential_available, referential);
    expect_same(r, from_msg(*raw));
  }
}

TEST(ConvertRoundTrip, ComponentStatus) {
  const auto s = test::make_status();
  expect_same(s, from_msg(*to_msg(s)));
}

TEST(ConvertRoundTrip, RunControlStartAndEnd) {
  for (auto kind : {msg::RunControlKind::kStart, msg::RunControlKind::kEnd}) {
    const auto r = test::make_run_control(kind);
    expect_same(r, from_msg(*to_msg(r)));
  }
}

TEST(ConvertRoundTrip, SampleMoveTransfersOwnership) {
  auto a = to_msg(test::make_query(8));
  Sample<aben_FetchQuery> b = std::move(a);
  EXPECT_EQ(a->request_id, nullptr);
  EXPECT_STREQ(b->request_id, "run-a/8");
}

TEST(ConvertReject, ImageByteLengthMismatch) {
  auto raw = to_msg(test::make_query(1));
  std::vector<unsigned char> shorter(64 * 48 * 3 - 1, 7);
  set_bytes(raw->image.data, shorter.data(), shorter.size());
  expect_rejected([&] { from_msg(*raw); }, "FetchQuery.image.data");
}

TEST(ConvertReject, UnknownEncoding) {
  auto raw = to_msg(test::make_query(1));
  set_string(raw->image.encoding, "yuv422");
  expect_rejected([&] { from_msg(*raw); }, "FetchQuery.image.encoding");
}

TEST(ConvertReject, ZeroImageSize) {
  auto raw = to_msg(test::make_query(1));
  raw->image.width = 0;
  expect_rejected([&] { from_msg(*raw); }, "FetchQuery.image.width");
}

TEST(ConvertReject, BoxOutsideImage) {
  auto raw = to_msg(test::make_query(1));
  raw->target.x = 60;  // 60 + 10.125 > 64
  expect_rejected([&] { from_msg(*raw); }, "FetchQuery.target");
  raw = to_msg(test::make_query(1));
  raw->source.y = -1;
  expect_rejected([&] { from_msg(*raw); }, "FetchQuery.source");
}

TEST(ConvertReject, NaNInBox) {
  auto raw = to_msg(test::make_query(1));
  raw->target.w = std::numeric_limits<float>::quiet_NaN();
  expect_rejected([&] { from_msg(*raw); }, "FetchQuery.target");
}

TEST(ConvertReject, EmptyRequestId) {
  auto raw = to_msg(test::make_query(1));
  set_string(raw->request_id, "");
  expect_rejected([&] { from_msg(*raw); }, "FetchQuery.request_id");
}

TEST(ConvertReject, MalformedDomainQueryIsNotConverted) {
  auto q = test::make_query(1);
  q.target.x = 1000;
  expect_rejected([&] { to_msg(q); }, "FetchQuery.target");
}

TEST(ConvertReject, FeatureMapSizeMismatch) {
  auto raw = to_msg(test::make_features(1));
  raw->scene.width = 6;  // data has 8*7*5 values
  expect_rejected([&] { from_msg(*raw); }, "EncodedFeatures.scene.data");
}

TEST(ConvertReject, XRelNotFifteenValues) {
  auto f = test::make_features(1);
  f.x_rel = Eigen::VectorXf::Zero(16);
  expect_rejected([&] { to_msg(f); }, "EncodedFeatures.x_rel");
  auto raw = to_msg(test::make_features(1));
  raw->x_rel._length = 14;  // a shorter view of the same buffer
  expect_rejected([&] { from_msg(*raw); }, "EncodedFeatures.x_rel");
}

TEST(ConvertReject, NaNInFeatures) {
  auto raw = to_msg(test::make_features(1));
  raw->scene.data._buffer[17] = std::numeric_limits<float>::quiet_NaN();
  expect_rejected([&] { from_msg(*raw); }, "EncodedFeatures.scene");
  raw = to_msg(test::make_features(1));
  raw->source_feature._buffer[0] = std::numeric_limits<float>::infinity();
  expect_rejected([&] { from_msg(*raw); }, "EncodedFeatures.source_feature");
}

TEST(ConvertReject, AttentionSizeMismatch) {
  auto raw = to_msg(test::make_instruction(1));
  raw->linguistic_attention.cols = 4;
  expect_rejected([&] { from_msg(*raw); }, "Instruction.linguistic_attention.data");
  raw = to_msg(test::make_instruction(1));
  raw->visual_attention.maps = 11;
  expect_rejected([&] { from_msg(*raw); }, "Instruction.visual_attention.data");
}

TEST(ConvertReject, UnknownEnums) {
  auto s = to_msg(test::make_status());
  s->kind = static_cast<aben_ComponentKind>(42);
  expect_rejected([&] { from_msg(*s); }, "ComponentStatus.kind");
  s = to_msg(test::make_status());
  s->state = static_cast<aben_ComponentState>(-1);
  expect_rejected([&] { from_msg(*s); }, "ComponentStatus.state");
  auto r = to_msg(test::make_run_control(msg::RunControlKind::kEnd));
  r->kind = static_cast<aben_RunControlKind>(9);
  expect_rejected([&] { from_msg(*r); }, "RunControl.kind");
}

TEST(ConvertReject, MetricReportOutOfRange) {
  auto raw = to_msg(test::make_report(true));
  raw->referential_success = 2.0;
  expect_rejected([&] { from_msg(*raw); }, "MetricReport.referential_success");
  raw = to_msg(test::make_report(false));
  raw->referential_success = 2.0;  // ignored: not available
  EXPECT_FALSE(from_msg(*raw).referential_success.has_value());
}

TEST(ConvertDescribe, NamesTheKey) {
  EXPECT_EQ(describe(*to_msg(test::make_query(9))), "FetchQuery request 'run-a/9'");
  EXPECT_EQ(describe(*to_msg(test::make_status())), "ComponentStatus instance 'decoder#3'");
  // A 10 MB id from a peer stays a short log line that says how long it was.
  auto raw = to_msg(test::make_query(9));
  set_string(raw->request_id, std::string(10'000'000, 'x'));
  const std::string line = describe(*raw);
  EXPECT_LT(line.size(), 260u);
  EXPECT_NE(line.find("... (10000000 bytes)"), std::string::npos) << line;
}

}  // namespace
}  // namespace aben::dds
