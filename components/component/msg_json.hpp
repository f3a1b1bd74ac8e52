#pragma once
// Domain messages (common/msg) as JSON, for aben-inspect (echo, record, play) and logs.
//   kSummary: images become {width, height, encoding, bytes, fnv1a}, float arrays and maps
//             {shape, min, max, mean}; readable on a terminal.
//   kFull:    every byte and value (images base64), so from_json() gives the sample back
//             exactly (record / play).
// from_json throws std::invalid_argument naming the message type and field.
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "aben/msg/messages.hpp"

namespace aben::component {

enum class JsonDetail { kSummary, kFull };

nlohmann::json to_json(const msg::FetchQuery& m, JsonDetail d);
nlohmann::json to_json(const msg::EncodedFeatures& m, JsonDetail d);
nlohmann::json to_json(const msg::Instruction& m, JsonDetail d);
nlohmann::json to_json(const msg::MetricReport& m, JsonDetail d = JsonDetail::kFull);
nlohmann::json to_json(const msg::ComponentStatus& m, JsonDetail d = JsonDetail::kFull);
nlohmann::json to_json(const msg::RunControl& m, JsonDetail d = JsonDetail::kFull);

// Inverse of to_json(kFull). T is one of the six message types.
template <typename T>
T from_json(const nlohmann::json& j);

std::string base64_encode(const unsigned char* data, std::size_t size);
std::string base64_decode(std::string_view text);  // throws std::invalid_argument

}  // namespace aben::component
