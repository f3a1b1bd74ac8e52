#include <stdexcept>

#include "aben/model/aben.hpp"
#include "aben/model/format_header.hpp"
#include "aben/nn/checkpoint.hpp"

namespace aben::model {
namespace {
constexpr const char* kFormat = "aben-model";
constexpr int kFormatVersion = 1;
}  // namespace

nlohmann::json read_format_header(const nn::Checkpoint& ck, const std::string& where, const char* format,
                                  int version, const char* kind) {
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(ck.config);
  } catch (const nlohmann::json::exception& e) {
    throw nn::CheckpointError(where + "the configuration is not valid JSON (" + e.what() + ")");
  }
  if (!header.is_object() || header.value("format", std::string()) != format)
    throw nn::CheckpointError(where + "is a checkpoint but not " + kind + " (no \"format\": \"" + format +
                              "\")");
  if (!header.contains("version") || !header["version"].is_number_integer() ||
      header["version"].get<int>() != version)
    throw nn::CheckpointError(
        where + "unsupported " + format + " version " +
        (header.contains("version") ? header["version"].dump() : std::string("(missing)")) +
        " (this build reads version " + std::to_string(version) + ")");
  return header;
}

void save_model(const std::filesystem::path& path, const AbenConfig& config,
                const std::vector<std::string>& vocabulary, const nn::ParamStore<float>& store,
                const nlohmann::json& extra, const nn::Adam<float>* adam) {
  config.validate();
  if (static_cast<nn::Index>(vocabulary.size()) != config.vocab_size)
    throw std::invalid_argument("save_model '" + path.string() + "': vocabulary has " +
                                std::to_string(vocabulary.size()) + " entries, config.vocab_size is " +
                                std::to_string(config.vocab_size));
  const nlohmann::json header = {
      {"format", kFormat}, {"version", kFormatVersion}, {"config", config.to_json()}, {"extra", extra}};
  nn::write_checkpoint(path.string(), nn::checkpoint_from_store(store, header.dump(), vocabulary, adam));
}

LoadedModel load_model(const std::filesystem::path& path) {
  const std::string where = "model file '" + path.string() + "': ";
  const nn::Checkpoint ck = nn::read_checkpoint(path.string());
  const nlohmann::json header = read_format_header(ck, where, kFormat, kFormatVersion, "an aben model");
  LoadedModel out;
  try {
    out.config = AbenConfig::from_json(header.at("config"));
    out.config.validate();
  } catch (const std::exception& e) {
    throw nn::CheckpointError(where + "bad configuration: " + e.what());
  }
  out.extra = header.value("extra", nlohmann::json{});
  out.vocabulary = ck.vocab;
  if (static_cast<nn::Index>(out.vocabulary.size()) != out.config.vocab_size)
    throw nn::CheckpointError(where + "vocabulary has " + std::to_string(out.vocabulary.size()) +
                              " entries, the configuration says " + std::to_string(out.config.vocab_size));
  out.store = std::make_unique<nn::ParamStore<float>>();
  out.model = std::make_unique<Aben<float>>(out.config, *out.store);
  if (ck.has_optimizer) {
    nn::Adam<float> adam(*out.store);
    nn::load_store_from_checkpoint(ck, *out.store, &adam);
    out.has_optimizer_state = true;
    out.adam_steps = adam.steps();
  } else {
    nn::load_store_from_checkpoint(ck, *out.store);
  }
  return out;
}

}  // namespace aben::model
