#pragma once
// Writer: an MCAP file as Foxglove and rosbag2 write them. Layout:
//   magic, Header, then Chunks (uncompressed; Schema, Channel and Message records, CRC32 of the
//   records) each followed by one Message Index per channel it holds, Data End (CRC32 of the
//   data section), the summary (Schema and Channel copies, Statistics, Chunk Indexes), one
//   Summary Offset per summary group, the Footer (summary CRC32) and the magic again.
// Nothing is readable by index until finish() has written the summary; a file cut short
// before that is rejected by readers with the reason (see Reader).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "aben/mcap/crc32.hpp"
#include "aben/mcap/records.hpp"

namespace aben::mcap {

struct WriterOptions {
  std::string profile = "ros2";  // the well-known profile rosbag2 writes
  std::string library = "aben-mcap";
  std::uint64_t chunk_size = 1u << 20;  // a chunk is closed once its records reach this many bytes
};

class Writer {
 public:
  // Creates (truncates) `path` and writes the magic and the Header; throws std::runtime_error
  // naming the file when it cannot.
  explicit Writer(const std::filesystem::path& path, WriterOptions options = {});
  // Finishes the file if finish() was not called (errors are swallowed: call finish()).
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Ids start at 1 and are handed out in order.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  // Times are nanoseconds (since the Unix epoch for aben). `sequence` is the channel's counter.
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
             std::uint64_t publish_time, std::span<const std::uint8_t> data);
  // Closes the last chunk and writes Data End, the summary and the Footer. Idempotent.
  void finish();

  std::uint64_t message_count() const { return statistics_.message_count; }
  const std::filesystem::path& path() const { return path_; }

 private:
  void emit(std::span<const std::uint8_t> bytes);
  void flush_chunk();
  void check_stream(const char* what);

  std::filesystem::path path_;
  WriterOptions options_;
  std::ofstream out_;
  std::uint64_t offset_ = 0;  // bytes written so far
  Crc32 data_crc_;            // of every byte before Data End
  Crc32 summary_crc_;         // from the summary's start through the Footer's offsets
  bool in_data_ = true, finished_ = false;

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  Statistics statistics_;
  std::vector<ChunkIndex> chunk_indexes_;

  Bytes chunk_;  // the records of the open chunk
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>>
      chunk_index_;  // log_time, offset
};

}  // namespace aben::mcap
