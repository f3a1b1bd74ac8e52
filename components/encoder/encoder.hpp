#pragma once
// aben-encoder: FetchQuery -> EncodedFeatures.
//   * the target and source crops through the backbone (pooled features, the encoder input of
//     ABEN), the whole scene through the backbone (the feature map v_f of the visual attention
//     branch) -- the same calls (Backbone::forward_crops / forward) as the feature cache the
//     model was trained on, so served features equal training features;
//   * x_rel RAW (model::relation_features, Eq. 2). Standardisation statistics belong to the
//     trained model (the training split's statistics travel in the model file,
//     extra["relation_stats"]): the decoder standardises, so one encoder serves any model of
//     its backbone.
// Two layers: EncoderCore::process() (pure, no DDS) and run_encoder() (the worker loop).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "aben/msg/encoded_features.hpp"
#include "aben/msg/fetch_query.hpp"
#include "aben/vision/backbone.hpp"
#include "aben/vision/open_backbone.hpp"
#include "component/options.hpp"
#include "component/worker.hpp"

namespace aben::encoder {

struct EncoderLimits {
  int max_side = 8192;  // queries with a larger image side are rejected as oversized
};

class EncoderCore {
 public:
  EncoderCore(std::unique_ptr<vision::Backbone> backbone, std::string worker_id, EncoderLimits limits = {});

  // Throws std::invalid_argument naming the field (oversized image, box outside the image).
  msg::EncodedFeatures process(const msg::FetchQuery& q);
  // process() of each query; a failure becomes an error string, the rest go on.
  std::vector<component::Processed<msg::EncodedFeatures>> process_batch(
      const std::vector<msg::FetchQuery>& queries);

  const vision::Backbone& backbone() const { return *backbone_; }

 private:
  std::unique_ptr<vision::Backbone> backbone_;
  std::string worker_id_;
  EncoderLimits limits_;
};

struct EncoderConfig {
  component::CommonOptions common;
  component::WorkerOptions worker;
  vision::BackboneSpec backbone;
  EncoderLimits limits;
  bool handle_signals = true;
};

component::WorkerSummary run_encoder(const EncoderConfig& config);

}  // namespace aben::encoder
