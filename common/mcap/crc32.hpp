#pragma once
// CRC-32 (ISO-HDLC: reflected polynomial 0xEDB88320, as zlib's crc32), the checksum MCAP uses for
// chunks, the data section and the summary section.
#include <cstddef>
#include <cstdint>
#include <span>

namespace aben::mcap {

class Crc32 {
 public:
  void update(std::span<const std::uint8_t> bytes);
  std::uint32_t value() const { return ~state_; }

 private:
  std::uint32_t state_ = 0xFFFFFFFFu;
};

std::uint32_t crc32(std::span<const std::uint8_t> bytes);

}  // namespace aben::mcap
