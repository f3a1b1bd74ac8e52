#include "model/aben.hpp"

#include <stdexcept>

namespace aben::model {

nlohmann::json AbenConfig::to_json() const { throw std::logic_error("AbenConfig::to_json: not implemented yet"); }
AbenConfig AbenConfig::from_json(const nlohmann::json&) {
  throw std::logic_error("AbenConfig::from_json: not implemented yet");
}
AbenConfig AbenConfig::preset(std::string_view) { throw std::logic_error("AbenConfig::preset: not implemented yet"); }
void AbenConfig::validate() const {}
nn::Index AbenConfig::vab_map_h() const { return vab_avg_pool ? (map_h - 2) / 2 + 1 : map_h; }
nn::Index AbenConfig::vab_map_w() const { return vab_avg_pool ? (map_w - 2) / 2 + 1 : map_w; }

}  // namespace aben::model
