#include "aben/model/model_bundle.hpp"

#include <stdexcept>
#include <vector>

#include "aben/model/neighbourhood.hpp"
#include "aben/util/hash.hpp"

namespace aben::model {

namespace {

const nlohmann::json& key_of(const nlohmann::json& extra, const char* key, const std::string& where) {
  if (!extra.is_object() || !extra.contains(key))
    throw std::invalid_argument(where + ": extra[\"" + key +
                                "\"] is missing (not a model file aben-train wrote?)");
  return extra.at(key);
}

std::string string_of(const nlohmann::json& extra, const char* key, const std::string& where) {
  const auto& v = key_of(extra, key, where);
  if (!v.is_string() || v.get<std::string>().empty())
    throw std::invalid_argument(where + ": extra[\"" + key + "\"] must be a non-empty string");
  return v.get<std::string>();
}

RelationFeatures relation_array(const nlohmann::json& stats, const char* part, const std::string& where) {
  const std::string field = where + ": extra[\"relation_stats\"][\"" + part + "\"]";
  if (!stats.is_object() || !stats.contains(part) || !stats.at(part).is_array() ||
      stats.at(part).size() != kRelationDim)
    throw std::invalid_argument(field + " must hold " + std::to_string(kRelationDim) + " numbers");
  RelationFeatures out{};
  for (int d = 0; d < kRelationDim; ++d) {
    const auto& v = stats.at(part)[static_cast<std::size_t>(d)];
    if (!v.is_number()) throw std::invalid_argument(field + "[" + std::to_string(d) + "] is not a number");
    out[static_cast<std::size_t>(d)] = v.get<float>();
  }
  return out;
}

}  // namespace

nlohmann::json ModelRecord::to_json() const {
  return {{"tokenizer", tokenizer},
          {"backbone_id", backbone_id},
          {"relation_stats", {{"mean", relation_stats.mean}, {"std", relation_stats.std}}}};
}

ModelRecord ModelRecord::from_json(const nlohmann::json& extra, const std::string& where) {
  ModelRecord r;
  r.tokenizer = string_of(extra, "tokenizer", where);
  r.backbone_id = string_of(extra, "backbone_id", where);
  const auto& stats = key_of(extra, "relation_stats", where);
  r.relation_stats.mean = relation_array(stats, "mean", where);
  r.relation_stats.std = relation_array(stats, "std", where);
  for (int d = 0; d < kRelationDim; ++d)
    if (!(r.relation_stats.std[static_cast<std::size_t>(d)] > 0))
      throw std::invalid_argument(where + ": extra[\"relation_stats\"][\"std\"][" + std::to_string(d) +
                                  "] must be positive");
  return r;
}

AbenBatch<float> ModelBundle::decode_batch(std::span<const DecodeInput> inputs) const {
  const AbenConfig& c = config();
  const auto n = static_cast<nn::Index>(inputs.size());
  const nn::Index px = c.map_h * c.map_w;
  AbenBatch<float> b;
  b.target.resize(c.target_dim, n);
  b.source.resize(c.source_dim, n);
  b.relation.resize(kRelationDim, n);
  b.scene.resize(c.map_channels, px * n);
  if (c.neighbourhood) b.neighbourhood.resize(c.neighbourhood_dim(), n);
  for (nn::Index k = 0; k < n; ++k) {
    const DecodeInput& in = inputs[static_cast<std::size_t>(k)];
    const std::string where = "decode input " + std::to_string(k);
    if (in.target.size() != c.target_dim || in.source.size() != c.source_dim)
      throw std::invalid_argument(where + ": target/source features of " + std::to_string(in.target.size()) +
                                  "/" + std::to_string(in.source.size()) + " values, the model expects " +
                                  std::to_string(c.target_dim) + "/" + std::to_string(c.source_dim));
    if (in.scene.rows() != c.map_channels || in.scene.cols() != px)
      throw std::invalid_argument(where + ": scene map (" + std::to_string(in.scene.rows()) + ", " +
                                  std::to_string(in.scene.cols()) + "), the model expects (" +
                                  std::to_string(c.map_channels) + ", " + std::to_string(px) + ")");
    b.target.col(k) = in.target;
    b.source.col(k) = in.source;
    const RelationFeatures rel = standardise(in.raw_relation, record.relation_stats);
    for (int d = 0; d < kRelationDim; ++d) b.relation(d, k) = rel[static_cast<std::size_t>(d)];
    b.scene.middleCols(k * px, px) = in.scene;
    if (c.neighbourhood)
      b.neighbourhood.col(k) = neighbourhood_features(in.scene, static_cast<int>(c.map_h),
                                                      static_cast<int>(c.map_w), in.raw_relation);
  }
  return b;
}

ModelBundle make_model_bundle(LoadedModel loaded, std::string id, const std::string& where) {
  if (!loaded.model) throw std::invalid_argument(where + ": the loaded model has no network");
  ModelBundle b;
  b.record = ModelRecord::from_json(loaded.extra, where);
  try {
    b.codec = std::make_unique<text::SentenceCodec>(
        text::SentenceCodec::from_model(b.record.tokenizer, loaded.vocabulary));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": " + e.what());
  }
  if (b.codec->vocab_size() != loaded.config.vocab_size)
    throw std::invalid_argument(where + ": the vocabulary has " + std::to_string(b.codec->vocab_size()) +
                                " tokens, the network " + std::to_string(loaded.config.vocab_size));
  b.loaded = std::move(loaded);
  b.id = std::move(id);
  return b;
}

ModelBundle load_model_bundle(const std::filesystem::path& path) {
  LoadedModel m = load_model(path);
  std::string id = path.filename().string() + "@" + util::hex64(util::fnv1a64_of_file(path));
  return make_model_bundle(std::move(m), std::move(id), "model file " + path.string());
}

}  // namespace aben::model
