#pragma once
// Reader: opens an MCAP file, checks its frame (magic, Header, Footer, the summary CRC) and its
// summary, then streams the messages of the data section in file order, checking each chunk's
// CRC. Anything malformed throws FormatError saying what is wrong and at which byte, e.g.
//   "run.mcap: byte 912: Chunk record: CRC32 of the records is 0x1c291ca3, the chunk says 0x9e83486d"
// Only uncompressed chunks are read (what aben writes); a compressed one is refused by name.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "aben/mcap/records.hpp"

namespace aben::mcap {

struct MessageView {
  const Channel& channel;
  std::uint32_t sequence;
  std::uint64_t log_time, publish_time;
  std::span<const std::uint8_t> data;  // valid during the callback only
};

// Whether `path` starts with the MCAP magic (false for a missing or short file).
bool has_mcap_magic(const std::filesystem::path& path);

class Reader {
 public:
  explicit Reader(const std::filesystem::path& path);

  const Header& header() const { return header_; }
  // From the summary section, or from a scan of the data section when the file has none.
  const std::map<std::uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<std::uint16_t, Channel>& channels() const { return channels_; }
  const std::optional<Statistics>& statistics() const { return statistics_; }
  const std::vector<ChunkIndex>& chunk_indexes() const { return chunk_indexes_; }
  const Schema* schema_of(const Channel& c) const;

  // Every Message record of the data section, in file order (for aben's files: log_time order),
  // until on_message returns false. Also checks the data section's CRC when Data End has one
  // (after the last message). Returns the number of messages passed to on_message.
  std::uint64_t for_each_message(const std::function<bool(const MessageView&)>& on_message);

 private:
  struct Record {
    std::uint8_t opcode;
    std::uint64_t offset;  // of the opcode
    Bytes content;
  };
  // Reads the record at `offset`, or throws naming the offset when the file ends inside it.
  Record read_record(std::uint64_t offset, const char* section);
  Bytes read_at(std::uint64_t offset, std::uint64_t n, const std::string& what);
  std::string at(std::uint64_t offset) const;  // "run.mcap: byte 123"
  void read_summary(std::uint64_t summary_start, std::uint64_t footer_offset, std::uint32_t summary_crc);
  // Schemas and channels of the data section (chunk contents included), for files without a summary.
  void scan_definitions();
  void add_schema(Schema s, std::uint64_t offset);
  void add_channel(Channel c, std::uint64_t offset);
  // Walks the data section; on_record gets the records at top level and inside chunks, until it
  // returns false.
  void walk_data(const std::function<bool(std::uint8_t opcode, std::uint64_t offset,
                                          std::span<const std::uint8_t> content)>& on_record);

  std::filesystem::path path_;
  std::ifstream in_;
  std::uint64_t size_ = 0;
  std::uint64_t data_end_limit_ = 0;  // the data section lies before this offset
  Header header_;
  std::uint64_t first_data_offset_ = 0;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::optional<Statistics> statistics_;
  std::vector<ChunkIndex> chunk_indexes_;
};

}  // namespace aben::mcap
