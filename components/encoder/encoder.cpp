#include "encoder/encoder.hpp"

#include <algorithm>
#include <chrono>
#include <opencv2/imgproc.hpp>

#include "aben/model/relation_features.hpp"
#include "aben/util/log.hpp"

namespace aben::encoder {

EncoderCore::EncoderCore(std::unique_ptr<vision::Backbone> backbone, std::string worker_id,
                         EncoderLimits limits)
    : backbone_(std::move(backbone)), worker_id_(std::move(worker_id)), limits_(limits) {
  if (!backbone_) throw std::invalid_argument("EncoderCore: no backbone");
}

msg::EncodedFeatures EncoderCore::process(const msg::FetchQuery& q) {
  const auto t0 = std::chrono::steady_clock::now();
  msg::validate(q);
  if (q.image.cols > limits_.max_side || q.image.rows > limits_.max_side)
    throw std::invalid_argument("FetchQuery.image: oversized " + std::to_string(q.image.cols) + "x" +
                                std::to_string(q.image.rows) + " (limit " + std::to_string(limits_.max_side) +
                                " per side)");
  cv::Mat rgb = q.image;
  if (q.encoding == msg::PixelEncoding::kBgr8) cv::cvtColor(q.image, rgb, cv::COLOR_BGR2RGB);
  const Box boxes[2] = {q.target, q.source};
  const vision::Features crops = backbone_->forward_crops(rgb, boxes, "FetchQuery.target/source");
  const vision::Features scene = backbone_->forward(rgb, vision::InputKind::kScene);
  const model::RelationFeatures rel =
      model::relation_features(q.target, q.source, q.image.cols, q.image.rows);

  msg::EncodedFeatures f;
  f.request_id = q.request_id;
  f.run_id = q.run_id;
  f.seq = q.seq;
  f.image_width = q.image.cols;
  f.image_height = q.image.rows;
  f.target = q.target;
  f.source = q.source;
  f.target_feature = crops.pooled.col(0);
  f.source_feature = crops.pooled.col(1);
  // Copied element by element: GCC 12 flags Eigen's AVX-512 copy of these 15 floats as reading past them.
  f.x_rel.resize(model::kRelationDim);
  std::copy(rel.begin(), rel.end(), f.x_rel.data());
  f.scene.height = static_cast<int>(scene.size.h);
  f.scene.width = static_cast<int>(scene.size.w);
  f.scene.values = scene.map_of(0);  // (C, h*w): row = channel, column y*w + x
  f.backbone_id = backbone_->id();
  f.worker_id = worker_id_;
  f.capture_time_ns = q.capture_time_ns;
  f.encode_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return f;
}

std::vector<component::Processed<msg::EncodedFeatures>> EncoderCore::process_batch(
    const std::vector<msg::FetchQuery>& queries) {
  std::vector<component::Processed<msg::EncodedFeatures>> out(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) {
    try {
      out[i].output = process(queries[i]);
    } catch (const std::invalid_argument& e) {
      out[i].error = e.what();
    }
  }
  return out;
}

component::WorkerSummary run_encoder(const EncoderConfig& c) {
  auto backbone = vision::open_backbone(c.backbone);
  log::info("backbone ", backbone->id(), " (", backbone->channels(), " channels, scene map ",
            backbone->map_size(vision::InputKind::kScene).h, "x",
            backbone->map_size(vision::InputKind::kScene).w, ")");
  component::Node node(msg::ComponentKind::kEncoder, c.common, c.handle_signals);
  EncoderCore core(std::move(backbone), node.status().instance_id(), c.limits);
  return component::run_worker<msg::FetchQuery, msg::EncodedFeatures>(
      node, c.worker, [&](const std::vector<msg::FetchQuery>& qs) { return core.process_batch(qs); });
}

}  // namespace aben::encoder
