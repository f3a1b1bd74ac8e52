#include <stdexcept>
#include <string>

#include "aben/model/aben.hpp"

namespace aben::model {
namespace {

void bad(const std::string& key, const std::string& what) {
  throw std::invalid_argument("AbenConfig: \"" + key + "\" " + what);
}

template <typename V>
void read(const nlohmann::json& j, const char* key, V& out) {
  if (!j.contains(key)) bad(key, "is missing");
  const auto& v = j.at(key);
  try {
    if constexpr (std::is_same_v<V, bool>) {
      if (!v.is_boolean()) bad(key, "must be a boolean, got " + v.dump());
    } else if constexpr (std::is_same_v<V, std::string>) {
      if (!v.is_string()) bad(key, "must be a string, got " + v.dump());
    } else if constexpr (std::is_floating_point_v<V>) {
      if (!v.is_number()) bad(key, "must be a number, got " + v.dump());
    } else {
      if (!v.is_number_integer()) bad(key, "must be an integer, got " + v.dump());
    }
    out = v.get<V>();
  } catch (const nlohmann::json::exception& e) {
    bad(key, std::string("cannot be read: ") + e.what());
  }
}

}  // namespace

nlohmann::json AbenConfig::to_json() const {
  return nlohmann::json{{"preset", preset_name},
                        {"architecture", architecture},
                        {"target_dim", target_dim},
                        {"source_dim", source_dim},
                        {"map_channels", map_channels},
                        {"map_h", map_h},
                        {"map_w", map_w},
                        {"vab_avg_pool", vab_avg_pool},
                        {"hidden", hidden},
                        {"embed", embed},
                        {"gen_hidden", gen_hidden},
                        {"vab_channels", vab_channels},
                        {"lstm_layers", lstm_layers},
                        {"context", context},
                        {"vocab_size", vocab_size},
                        {"max_length", max_length},
                        {"pad_id", pad_id},
                        {"bos_id", bos_id},
                        {"eos_id", eos_id},
                        {"embedding", embedding},
                        {"freeze_embedding", freeze_embedding},
                        {"embedding_dim", embedding_dim},
                        {"dropout", dropout},
                        {"feature_dropout", feature_dropout},
                        {"standardise_features", standardise_features},
                        {"neighbourhood", neighbourhood}};
}

AbenConfig AbenConfig::from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("AbenConfig: expected a JSON object, got " + j.dump());
  AbenConfig c;
  read(j, "preset", c.preset_name);
  read(j, "target_dim", c.target_dim);
  read(j, "source_dim", c.source_dim);
  read(j, "map_channels", c.map_channels);
  read(j, "map_h", c.map_h);
  read(j, "map_w", c.map_w);
  read(j, "vab_avg_pool", c.vab_avg_pool);
  read(j, "hidden", c.hidden);
  read(j, "embed", c.embed);
  read(j, "gen_hidden", c.gen_hidden);
  read(j, "vab_channels", c.vab_channels);
  read(j, "lstm_layers", c.lstm_layers);
  read(j, "context", c.context);
  read(j, "vocab_size", c.vocab_size);
  read(j, "max_length", c.max_length);
  read(j, "pad_id", c.pad_id);
  read(j, "bos_id", c.bos_id);
  read(j, "eos_id", c.eos_id);
  read(j, "embedding", c.embedding);
  read(j, "freeze_embedding", c.freeze_embedding);
  // Keys added after the first model files: optional, defaulted.
  if (j.contains("embedding_dim")) read(j, "embedding_dim", c.embedding_dim);
  if (j.contains("dropout")) read(j, "dropout", c.dropout);
  if (j.contains("feature_dropout")) read(j, "feature_dropout", c.feature_dropout);
  if (j.contains("standardise_features")) read(j, "standardise_features", c.standardise_features);
  if (j.contains("architecture")) read(j, "architecture", c.architecture);
  if (j.contains("neighbourhood")) read(j, "neighbourhood", c.neighbourhood);
  for (const auto& [key, value] : j.items()) {
    static const char* known[] = {"preset",        "target_dim",   "source_dim",      "map_channels",
                                  "map_h",         "map_w",        "vab_avg_pool",    "hidden",
                                  "embed",         "gen_hidden",   "vab_channels",    "lstm_layers",
                                  "context",       "vocab_size",   "max_length",      "pad_id",
                                  "bos_id",        "eos_id",       "embedding",       "freeze_embedding",
                                  "embedding_dim", "dropout",      "feature_dropout", "standardise_features",
                                  "architecture",  "neighbourhood"};
    bool found = false;
    for (const char* k : known) found = found || key == k;
    if (!found) bad(key, "is not a configuration key (typo?)");
  }
  return c;
}

AbenConfig AbenConfig::preset(std::string_view name) {
  AbenConfig c;
  c.preset_name = std::string(name);
  if (name == "paper") {
    // Table I of the paper; the 2x2 average pooling of the 7x7 map is Section IV-C.
    c.hidden = c.embed = c.gen_hidden = 768;
    c.vab_channels = 512;
    c.lstm_layers = 3;
    c.context = 10;
    c.vab_avg_pool = true;
  } else if (name == "cpu") {
    // Sized for the full default training (2,295 pairs = 72 batches of 32, ~100 epochs) in about
    // 30 minutes on 2 cores: a 16-step training step costs ~0.23 s of one core (model_bench
    // --custom 128 64 with OPENBLAS_NUM_THREADS=1); see docs/performance.md ("Model").
    c.hidden = c.embed = c.gen_hidden = 128;
    c.vab_channels = 64;
    c.lstm_layers = 3;
    c.context = 10;
    c.vab_avg_pool = true;
    c.standardise_features = true;  // docs/architecture.md, "Deviations from the paper"
    c.dropout = 0.2;                // regularisation of 1.6 M parameters on 2,295 pairs
    c.feature_dropout = 0.3;
  } else if (name == "table") {
    // The rows of the paper's table (launch_scripts/paper_table.sh): the cpu preset's network, its
    // own copy so that a change of "cpu" leaves the table's runs comparable (docs/architecture.md).
    c.hidden = c.embed = c.gen_hidden = 128;
    c.vab_channels = 64;
    c.lstm_layers = 3;
    c.context = 10;
    c.vab_avg_pool = true;
    c.standardise_features = true;
    c.dropout = 0.2;
    c.feature_dropout = 0.3;
  } else if (name == "tiny") {
    // Tests: every code path (3 layers, pooling, N > sequence length) at toy sizes.
    c.hidden = 6;
    c.embed = 5;
    c.gen_hidden = 7;
    c.vab_channels = 4;
    c.lstm_layers = 3;
    c.context = 3;
    c.map_h = c.map_w = 4;
    c.vab_avg_pool = true;
    c.standardise_features = true;
    c.max_length = 8;
  } else {
    throw std::invalid_argument("AbenConfig::preset: unknown preset '" + std::string(name) +
                                "' (expected paper, cpu, table or tiny)");
  }
  return c;
}

void AbenConfig::fit_backbone(nn::Index channels, nn::Spatial map) {
  target_dim = source_dim = map_channels = channels;
  map_h = map.h;
  map_w = map.w;
}

void AbenConfig::fit_vocabulary(nn::Index size, const text::SpecialIds& special) {
  vocab_size = size;
  pad_id = special.pad;
  bos_id = special.bos();
  eos_id = special.eos();
}

void AbenConfig::validate() const {
  auto positive = [](nn::Index v, const char* key) {
    if (v <= 0) bad(key, "must be positive, got " + std::to_string(v));
  };
  positive(target_dim, "target_dim");
  positive(source_dim, "source_dim");
  positive(map_channels, "map_channels");
  positive(map_h, "map_h");
  positive(map_w, "map_w");
  positive(hidden, "hidden");
  positive(embed, "embed");
  positive(gen_hidden, "gen_hidden");
  positive(vab_channels, "vab_channels");
  positive(lstm_layers, "lstm_layers");
  positive(context, "context");
  positive(vocab_size, "vocab_size");
  positive(max_length, "max_length");
  if (embedding_dim < 0)
    bad("embedding_dim", "must be 0 (= embed) or positive, got " + std::to_string(embedding_dim));
  if (vab_avg_pool && (map_h < 2 || map_w < 2))
    bad("vab_avg_pool",
        "needs a map of at least 2x2, got " + std::to_string(map_h) + "x" + std::to_string(map_w));
  for (auto [id, key] :
       {std::pair{pad_id, "pad_id"}, std::pair{bos_id, "bos_id"}, std::pair{eos_id, "eos_id"}})
    if (id < 0 || id >= vocab_size)
      bad(key,
          "= " + std::to_string(id) + " is outside the vocabulary [0, " + std::to_string(vocab_size) + ")");
  if (pad_id == eos_id || pad_id == bos_id) bad("pad_id", "must differ from bos_id and eos_id");
  if (architecture != "aben" && architecture != "multi-abn" && architecture != "vse")
    bad("architecture", "must be aben, multi-abn or vse, got '" + architecture + "'");
  if (embedding != "subword" && embedding != "bert" && embedding != "word-skipgram")
    bad("embedding", "must be subword, bert or word-skipgram, got '" + embedding + "'");
  if (!(dropout >= 0.0 && dropout < 1.0)) bad("dropout", "must be in [0, 1), got " + std::to_string(dropout));
  if (!(feature_dropout >= 0.0 && feature_dropout < 1.0))
    bad("feature_dropout", "must be in [0, 1), got " + std::to_string(feature_dropout));
}

nn::Index AbenConfig::vab_map_h() const { return vab_avg_pool ? (map_h - 2) / 2 + 1 : map_h; }
nn::Index AbenConfig::vab_map_w() const { return vab_avg_pool ? (map_w - 2) / 2 + 1 : map_w; }

}  // namespace aben::model
