#pragma once
// Private to common/model: the JSON header every file of this folder writes into its nn
// checkpoint's config string, {"format": F, "version": N, "config": ..., "extra": ...}.
#include <nlohmann/json.hpp>
#include <string>

#include "aben/nn/checkpoint.hpp"

namespace aben::model {

// The parsed header of `checkpoint`, whose "format" must be `format` (the file is `kind`: "an
// aben model", "a listener") and "version" `version`. Throws nn::CheckpointError starting with
// `where` and saying what is wrong.
nlohmann::json read_format_header(const nn::Checkpoint& checkpoint, const std::string& where,
                                  const char* format, int version, const char* kind);

}  // namespace aben::model
