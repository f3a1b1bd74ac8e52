#pragma once
// Filled-in domain messages with pseudo-random content, and field-by-field comparisons,
// shared by the converter and the pub/sub tests.
#include <gtest/gtest.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <string>

#include "aben/msg/messages.hpp"
#include "support/expect_rejected.hpp"

namespace aben::test {

inline msg::GridMaps random_grids(std::mt19937& rng, int maps, int h, int w) {
  std::uniform_real_distribution<float> u(-3.f, 3.f);
  msg::GridMaps g;
  g.height = h;
  g.width = w;
  g.values.resize(maps, h * w);
  for (Eigen::Index i = 0; i < g.values.size(); ++i) g.values.data()[i] = u(rng);
  return g;
}

inline Eigen::VectorXf random_vector(std::mt19937& rng, int n) {
  std::uniform_real_distribution<float> u(-1e3f, 1e3f);
  Eigen::VectorXf v(n);
  for (int i = 0; i < n; ++i) v(i) = u(rng);
  return v;
}

// A message of request `seq` of run "run-a", its other fields default.
template <typename M>
M of_request(std::uint64_t seq) {
  M m;
  m.request_id = "run-a/" + std::to_string(seq);
  m.run_id = "run-a";
  m.seq = seq;
  return m;
}

inline msg::FetchQuery make_query(std::uint64_t seq, int width = 64, int height = 48) {
  std::mt19937 rng(static_cast<unsigned>(seq) + 1);
  auto q = of_request<msg::FetchQuery>(seq);
  q.sample_id = "scene_" + std::to_string(seq);
  q.image.create(height, width, CV_8UC3);
  cv::randu(q.image, cv::Scalar::all(0), cv::Scalar::all(256));
  q.encoding = seq % 2 ? msg::PixelEncoding::kBgr8 : msg::PixelEncoding::kRgb8;
  q.target = {1.25f, 2.5f, 10.125f, 7.75f};
  q.source = {0, 0, static_cast<float>(width), static_cast<float>(height)};  // exactly the image
  q.references = {"bring me the blue glass", "", "the cup next to the teddy bear on the wagon"};
  q.scene_graph_json = R"({"objects":[{"id":1,"name":"glass"}]})";
  q.capture_time_ns = 1'700'000'000'123'456'789LL + static_cast<std::int64_t>(seq);
  return q;
}

inline msg::EncodedFeatures make_features(std::uint64_t seq) {
  std::mt19937 rng(static_cast<unsigned>(seq) + 100);
  auto f = of_request<msg::EncodedFeatures>(seq);
  f.image_width = 640;
  f.image_height = 480;
  f.target = {100.5f, 200.25f, 30, 40};
  f.source = {50, 150, 300, 200};
  f.target_feature = random_vector(rng, 512);
  f.source_feature = random_vector(rng, 256);
  f.x_rel = random_vector(rng, msg::kRelationFeatureCount);
  f.scene = random_grids(rng, 8, 7, 5);
  f.backbone_id = "resnet-tiny@3";
  f.worker_id = "encoder#2";
  f.encode_ms = 12.5;
  f.capture_time_ns = 42;
  return f;
}

inline msg::Instruction make_instruction(std::uint64_t seq) {
  std::mt19937 rng(static_cast<unsigned>(seq) + 200);
  auto i = of_request<msg::Instruction>(seq);
  i.text = "bring me the blue glass next to the teddy bear";
  i.tokens = {"bring", "me", "the", "blue", "glass", "next", "to", "the", "teddy", "bear"};
  i.linguistic_attention.resize(10, 3);
  for (Eigen::Index k = 0; k < i.linguistic_attention.size(); ++k)
    i.linguistic_attention.data()[k] = static_cast<float>(k) * 0.01f + 0.001f;
  i.visual_attention = random_grids(rng, 10, 4, 6);
  i.log_prob = -12.75f;
  i.model_id = "aben@7";
  i.worker_id = "decoder#1";
  i.encode_ms = 3.25;
  i.decode_ms = 8.5;
  i.capture_time_ns = -5;
  return i;
}

inline msg::MetricReport make_report(bool referential) {
  msg::MetricReport r;
  r.run_id = "run-a";
  r.sample_count = 900;
  r.expected_count = 1000;
  r.rejected_count = 3;
  r.bleu = {0.71, 0.52, 0.38, 0.27};
  r.rouge_l = 0.55;
  r.meteor = 0.24;
  r.cider = 1.35;
  if (referential) r.referential_success = 0.625;
  r.final_report = referential;
  r.model_id = "aben@7";
  r.report_time_ns = 99;
  return r;
}

inline msg::ComponentStatus make_status() {
  msg::ComponentStatus s;
  s.kind = msg::ComponentKind::kDecoder;
  s.instance_id = "decoder#3";
  s.host = "localhost";
  s.pid = 4242;
  s.state = msg::ComponentState::kDraining;
  s.processed_count = 123456789012ULL;
  s.rejected_count = 7;
  s.queue_length = 11;
  s.mean_latency_ms = 4.5;
  s.last_error = "Instruction.text: too long";
  s.status_time_ns = 77;
  return s;
}

inline msg::RunControl make_run_control(msg::RunControlKind kind) {
  msg::RunControl r;
  r.run_id = "run-a";
  r.kind = kind;
  r.query_count = 1000;
  r.description = "sim test split";
  r.time_ns = 1234;
  return r;
}

inline bool same_bytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), static_cast<std::size_t>(a.cols) * a.elemSize()) != 0) return false;
  return true;
}

inline void expect_same_value(const msg::GridMaps& a, const msg::GridMaps& b) {
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.width, b.width);
  ASSERT_EQ(a.values.rows(), b.values.rows());
  if (a.values.rows() > 0) {
    EXPECT_EQ(a.values, b.values);  // exact floats
  }
}
inline void expect_same_value(const cv::Mat& a, const cv::Mat& b) { EXPECT_TRUE(same_bytes(a, b)); }
template <typename Scalar, int R, int C>
void expect_same_value(const Eigen::Matrix<Scalar, R, C>& a, const Eigen::Matrix<Scalar, R, C>& b) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  EXPECT_EQ(a, b);  // exact floats
}
template <typename V>
void expect_same_value(const V& a, const V& b) {
  EXPECT_EQ(a, b);
}

// Expects the listed members of a and b to be equal, exactly.
template <typename T, typename... Members>
void expect_same_members(const T& a, const T& b, Members T::*... members) {
  (expect_same_value(a.*members, b.*members), ...);
}

inline void expect_same(const msg::FetchQuery& a, const msg::FetchQuery& b) {
  using M = msg::FetchQuery;
  expect_same_members(a, b, &M::request_id, &M::run_id, &M::seq, &M::sample_id, &M::image, &M::encoding,
                      &M::target, &M::source, &M::references, &M::scene_graph_json, &M::capture_time_ns);
}

inline void expect_same(const msg::EncodedFeatures& a, const msg::EncodedFeatures& b) {
  using M = msg::EncodedFeatures;
  expect_same_members(a, b, &M::request_id, &M::run_id, &M::seq, &M::image_width, &M::image_height,
                      &M::target, &M::source, &M::target_feature, &M::source_feature, &M::x_rel, &M::scene,
                      &M::backbone_id, &M::worker_id, &M::encode_ms, &M::capture_time_ns);
}

inline void expect_same(const msg::Instruction& a, const msg::Instruction& b) {
  using M = msg::Instruction;
  expect_same_members(a, b, &M::request_id, &M::run_id, &M::seq, &M::text, &M::tokens,
                      &M::linguistic_attention, &M::visual_attention, &M::log_prob, &M::model_id,
                      &M::worker_id, &M::encode_ms, &M::decode_ms, &M::capture_time_ns);
}

inline void expect_same(const msg::MetricReport& a, const msg::MetricReport& b) {
  using M = msg::MetricReport;
  expect_same_members(a, b, &M::run_id, &M::sample_count, &M::expected_count, &M::rejected_count, &M::bleu,
                      &M::rouge_l, &M::meteor, &M::cider, &M::referential_success, &M::final_report,
                      &M::model_id, &M::report_time_ns);
}

inline void expect_same(const msg::ComponentStatus& a, const msg::ComponentStatus& b) {
  using M = msg::ComponentStatus;
  expect_same_members(a, b, &M::kind, &M::instance_id, &M::host, &M::pid, &M::state, &M::processed_count,
                      &M::rejected_count, &M::queue_length, &M::mean_latency_ms, &M::last_error,
                      &M::status_time_ns);
}

inline void expect_same(const msg::RunControl& a, const msg::RunControl& b) {
  using M = msg::RunControl;
  expect_same_members(a, b, &M::run_id, &M::kind, &M::query_count, &M::description, &M::time_ns);
}

}  // namespace aben::test
