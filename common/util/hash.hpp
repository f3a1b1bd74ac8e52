#pragma once
// FNV-1a 64, the one hash of aben: checksums of checkpoints and feature caches, ids of models
// and backbones ("<name>@<16 hex digits>"), the owner of a request in load sharing, and image
// summaries. Not cryptographic: it detects accidents, not tampering.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace aben::util {

// Incremental: Fnv1a64 h; h.update(a, n); h.update(b, m); h.value() == fnv1a64(a ++ b).
class Fnv1a64 {
 public:
  static constexpr std::uint64_t kOffset = 0xcbf29ce484222325ULL;
  static constexpr std::uint64_t kPrime = 0x100000001b3ULL;

  void update(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) h_ = (h_ ^ p[i]) * kPrime;
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = kOffset;
};

inline std::uint64_t fnv1a64(const void* data, std::size_t size) {
  Fnv1a64 h;
  h.update(data, size);
  return h.value();
}
inline std::uint64_t fnv1a64(std::string_view s) { return fnv1a64(s.data(), s.size()); }

// Of a file's bytes, read in blocks. Throws std::runtime_error naming the file when it cannot be
// opened or read.
std::uint64_t fnv1a64_of_file(const std::filesystem::path& path);

// 16 lowercase hex digits, zero-padded.
std::string hex64(std::uint64_t v);

}  // namespace aben::util
