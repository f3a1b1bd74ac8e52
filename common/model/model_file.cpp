#include "model/aben.hpp"

#include <stdexcept>

namespace aben::model {

void save_model(const std::filesystem::path&, const AbenConfig&, const std::vector<std::string>&,
                const nn::ParamStore<float>&, const nlohmann::json&, bool) {
  throw std::logic_error("save_model: not implemented yet");
}
LoadedModel load_model(const std::filesystem::path&) { throw std::logic_error("load_model: not implemented yet"); }

}  // namespace aben::model
