#pragma once
// aben-decoder: EncodedFeatures -> Instruction, with the trained ABEN (common/model).
//   * checks the features against the model: backbone id (extra["backbone_id"]), pooled
//     feature sizes, scene map channels and size; a mismatch is a rejected sample;
//   * standardises the raw x_rel with the model's training statistics
//     (extra["relation_stats"]);
//   * greedy or beam decoding; publishes the text, the subword tokens (one per decoding step,
//     the final "[SEP]" included when the sentence ended), the LAB weights (steps x N) and the
//     VAB maps (steps x map_h x map_w), log-probability and per-stage timings.
// Two layers: DecoderCore::process_batch() (pure, no DDS) and run_decoder() (the worker loop).
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "aben/model/aben.hpp"
#include "aben/model/relation_features.hpp"
#include "aben/msg/encoded_features.hpp"
#include "aben/msg/instruction.hpp"
#include "aben/text/sentence_codec.hpp"
#include "common/options.hpp"
#include "common/worker.hpp"

namespace aben::decoder {

struct DecoderOptions {
  model::DecodeOptions decode{model::kDefaultToolBeamWidth};  // beam_width 1 = greedy
  bool check_backbone = true;  // reject features of another backbone than the model's
};

class DecoderCore {
 public:
  // `model_id` names the model in every Instruction.
  DecoderCore(model::LoadedModel model, std::string model_id, std::string worker_id,
              DecoderOptions options = {});
  // Reads a model file (model::load_model); model id "<file name>@<16 hex digits of its FNV-1a>".
  static std::unique_ptr<DecoderCore> from_file(const std::filesystem::path& path, std::string worker_id,
                                                DecoderOptions options = {});

  // Throws std::invalid_argument naming the field when the features do not fit the model.
  void check(const msg::EncodedFeatures& f) const;
  msg::Instruction process(const msg::EncodedFeatures& f);
  // One model call for every valid sample of the batch; invalid ones get an error.
  // decode_ms of each instruction is its share of the batch's decoding time.
  std::vector<component::Processed<msg::Instruction>> process_batch(
      const std::vector<msg::EncodedFeatures>& batch);

  const model::AbenConfig& config() const { return model_.config; }
  const std::string& model_id() const { return model_id_; }
  const std::string& backbone_id() const { return backbone_id_; }
  const text::SentenceCodec& codec() const { return *codec_; }

 private:
  model::LoadedModel model_;
  std::string model_id_, worker_id_, backbone_id_;
  DecoderOptions options_;
  std::unique_ptr<text::SentenceCodec> codec_;
  std::optional<model::RelationStats> relation_stats_;
};

struct DecoderConfig {
  component::CommonOptions common;
  component::WorkerOptions worker;
  std::filesystem::path model;
  DecoderOptions options;
  bool handle_signals = true;
};

component::WorkerSummary run_decoder(const DecoderConfig& config);

}  // namespace aben::decoder
