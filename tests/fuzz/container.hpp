#pragma once
// The input of the container targets (fuzz_checkpoint, fuzz_feature_cache): a file that starts
// with "ABENCKPT" is used as it is; anything else is one flags byte and a payload, which get a
// valid header (magic, version, size, checksum) so the fuzzer reaches the payload's parser
// instead of stopping at the checksum.
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "aben/util/hash.hpp"

namespace aben::fuzz {

inline std::string container_file(std::string_view input) {
  constexpr std::string_view kMagic = "ABENCKPT";
  if (input.empty() || input.substr(0, kMagic.size()) == kMagic) return std::string(input);
  const std::uint32_t version = 1;
  const std::uint32_t flags = static_cast<unsigned char>(input[0]) & 1u;  // bit 0: optimiser state
  const std::string_view payload = input.substr(1);
  const std::uint64_t payload_size = payload.size();
  const std::uint64_t checksum = util::fnv1a64(payload);
  std::string file(kMagic);
  auto append = [&file](const auto& v) { file.append(reinterpret_cast<const char*>(&v), sizeof v); };
  append(version);
  append(flags);
  append(payload_size);
  append(checksum);
  file.append(payload);
  return file;
}

}  // namespace aben::fuzz
