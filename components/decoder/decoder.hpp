#pragma once
// aben-decoder: EncodedFeatures -> Instruction, with the trained ABEN (common/model).
//   * checks the features against the model: backbone id (extra["backbone_id"]), pooled
//     feature sizes, scene map channels and size; a mismatch is a rejected sample;
//   * standardises the raw x_rel with the model's training statistics
//     (extra["relation_stats"]);
//   * greedy or beam decoding; publishes the text, the subword tokens (one per decoding step,
//     the final "[SEP]" included when the sentence ended), the LAB weights (steps x N) and the
//     VAB maps (steps x map_h x map_w), log-probability and per-stage timings;
//   * with a listener (--rerank listener), keeps the beam candidate the listener finds least
//     ambiguous instead of the most likely one, as aben-train --evaluate --rerank listener does.
// Two layers: DecoderCore::process_batch() (pure, no DDS) and run_decoder() (the worker loop).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "aben/model/aben.hpp"
#include "aben/model/listener.hpp"
#include "aben/model/model_bundle.hpp"
#include "aben/msg/encoded_features.hpp"
#include "aben/msg/instruction.hpp"
#include "component/options.hpp"
#include "component/worker.hpp"

namespace aben::decoder {

struct DecoderOptions {
  model::DecodeOptions decode{model::kDefaultToolBeamWidth};  // beam_width 1 = greedy
  bool check_backbone = true;  // reject features of another backbone than the model's
  model::DecodePrecision precision = model::DecodePrecision::kFp32;  // --precision (opt-in bf16)
  std::shared_ptr<const model::Listener> listener;  // --rerank listener: reranks the beam's candidates
};

class DecoderCore {
 public:
  // The bundle's id names the model in every Instruction. Throws std::invalid_argument when the
  // options' listener reads other feature sizes than the model's.
  DecoderCore(model::ModelBundle model, std::string worker_id, DecoderOptions options = {});
  // Reads a model file (model::load_model_bundle: it refuses a file without its record).
  static std::unique_ptr<DecoderCore> from_file(const std::filesystem::path& path, std::string worker_id,
                                                DecoderOptions options = {});

  // Throws std::invalid_argument naming the field when the features do not fit the model.
  void check(const msg::EncodedFeatures& f) const;
  msg::Instruction process(const msg::EncodedFeatures& f);
  // One model call for every valid sample of the batch; invalid ones get an error.
  // decode_ms of each instruction is its share of the batch's decoding time.
  std::vector<component::Processed<msg::Instruction>> process_batch(
      const std::vector<msg::EncodedFeatures>& batch);

  const model::AbenConfig& config() const { return model_.config(); }
  const std::string& model_id() const { return model_.id; }
  const std::string& backbone_id() const { return model_.record.backbone_id; }
  const text::SentenceCodec& codec() const { return *model_.codec; }

 private:
  // The index of the candidate the listener keeps (model::pick_candidate).
  std::size_t pick_by_listener(const model::DecodeInput& input,
                               const std::vector<model::Generation>& candidates) const;

  model::ModelBundle model_;
  std::string worker_id_;
  DecoderOptions options_;
};

struct DecoderConfig {
  component::CommonOptions common;
  component::WorkerOptions worker;
  std::filesystem::path model;
  std::filesystem::path listener;  // --listener: loaded into options.listener by run_decoder
  DecoderOptions options;
  bool handle_signals = true;
};

component::WorkerSummary run_decoder(const DecoderConfig& config);

}  // namespace aben::decoder
