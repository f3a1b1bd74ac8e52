#pragma once
// A model file as everything that decodes with it sees it: the network, the typed record of
// what it was trained on, the tokenizer, and the one way to build a decoding batch. aben-decoder,
// `aben-train --evaluate`, aben-viz and the trainer's resume all read a model file through
// load_model_bundle(), and the trainer writes the record with ModelRecord::to_json(), so there
// is one schema with one rule: a missing or malformed field is an error naming the file and
// the key, never a silent default.
//
// The record lives in save_model()'s `extra` JSON:
//   "tokenizer"       "wordpiece" | "word"  (text::SentenceCodec over the file's vocabulary)
//   "backbone_id"     the id of the backbone whose features the model was trained on
//   "relation_stats"  {"mean": [15], "std": [15]}: x_rel statistics of the training split
//   "trainer"         the trainer's own record (options, history; common/train), optional here
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "aben/model/aben.hpp"
#include "aben/model/relation_features.hpp"
#include "aben/text/sentence_codec.hpp"

namespace aben::model {

struct ModelRecord {
  std::string tokenizer;  // "wordpiece" | "word"
  std::string backbone_id;
  RelationStats relation_stats;

  // The keys above (the trainer adds its "trainer" key beside them).
  nlohmann::json to_json() const;
  // Throws std::invalid_argument "<where>: extra[\"<key>\"] ..." on a missing or malformed key.
  static ModelRecord from_json(const nlohmann::json& extra, const std::string& where);
};

// One sample to decode: pooled target and source features, the scene map (C, h*w) in the nn
// layout (column y*w + x), and x_rel as computed from the boxes (raw; the bundle standardises).
struct DecodeInput {
  const Eigen::VectorXf& target;
  const Eigen::VectorXf& source;
  const Eigen::MatrixXf& scene;
  RelationFeatures raw_relation;
};

struct ModelBundle {
  LoadedModel loaded;  // config, vocabulary, parameters, network, the raw extra JSON
  ModelRecord record;
  std::unique_ptr<text::SentenceCodec> codec;
  std::string id;  // "<file name>@<16 hex digits of the file's FNV-1a 64>"

  const AbenConfig& config() const { return loaded.config; }
  Aben<float>& network() const { return *loaded.model; }
  // The batch of `inputs`, x_rel standardised with the record's statistics. Throws
  // std::invalid_argument naming the sample and the field when a size does not fit the model.
  AbenBatch<float> decode_batch(std::span<const DecodeInput> inputs) const;
};

// Reads and checks a model file (model::load_model, then ModelRecord::from_json).
ModelBundle load_model_bundle(const std::filesystem::path& path);
// The same over a model already in memory (`where` names it in errors; `id` as above).
ModelBundle make_model_bundle(LoadedModel loaded, std::string id, const std::string& where);

}  // namespace aben::model
