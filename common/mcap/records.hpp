#pragma once
// The MCAP records aben writes and reads (https://mcap.dev/spec), their opcodes, and the
// little-endian encoding of their fields. Attachments and metadata are neither written nor read.
#include <array>
#include <cstdint>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace aben::mcap {

using Bytes = std::vector<std::uint8_t>;

// "\x89MCAP0\r\n": the first and last 8 bytes of every MCAP file (major version '0').
inline constexpr std::array<std::uint8_t, 8> kMagic{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};
// "Chunk", "Message", ... for error messages; "opcode 0x42" for unknown ones.
std::string opcode_name(std::uint8_t opcode);

// Every record is <opcode u8><content length u64><content>.
inline constexpr std::uint64_t kRecordPrefix = 9;
// Footer content: summary_start u64, summary_offset_start u64, summary_crc u32.
inline constexpr std::uint64_t kFooterContent = 20;

struct Header {
  std::string profile;  // "ros2"
  std::string library;  // free text naming the writer
};

struct Schema {
  std::uint16_t id = 0;  // 1..65535; 0 means "no schema"
  std::string name;      // "aben_msgs/msg/FetchQuery", "aben::FetchQuery"
  std::string encoding;  // "ros2msg", "omgidl"
  std::string data;      // the schema text
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;             // "/aben/fetch_query"
  std::string message_encoding;  // "cdr"
  std::map<std::string, std::string> metadata;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;  // earliest log_time, 0 without messages
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct ChunkIndex {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;  // of the Chunk record, from the start of the file
  std::uint64_t chunk_length = 0;        // of the whole record, opcode and length included
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;  // channel -> its Message Index record
  std::uint64_t message_index_length = 0;                        // all Message Index records after the chunk
  std::string compression;                                       // "" = none
  std::uint64_t compressed_size = 0;                             // of the chunk's records field
  std::uint64_t uncompressed_size = 0;
};

struct SummaryOffset {
  std::uint8_t group_opcode = 0;
  std::uint64_t group_start = 0;
  std::uint64_t group_length = 0;
};

// Appends fields in MCAP's encoding (little-endian integers, u32-length-prefixed strings and maps).
class RecordBuilder {
 public:
  RecordBuilder& u8(std::uint8_t v);
  RecordBuilder& u16(std::uint16_t v);
  RecordBuilder& u32(std::uint32_t v);
  RecordBuilder& u64(std::uint64_t v);
  RecordBuilder& str(std::string_view s);
  RecordBuilder& bytes(std::span<const std::uint8_t> b);  // raw, no prefix
  RecordBuilder& str_map(const std::map<std::string, std::string>& m);
  RecordBuilder& u16_u64_map(const std::map<std::uint16_t, std::uint64_t>& m);
  const Bytes& content() const { return content_; }
  Bytes& content() { return content_; }

 private:
  Bytes content_;
};

// The full record (opcode, length, content) of each kind.
Bytes record(Opcode op, std::span<const std::uint8_t> content);
Bytes encode(const Header& h);
Bytes encode(const Schema& s);
Bytes encode(const Channel& c);
Bytes encode(const Statistics& s);
Bytes encode(const ChunkIndex& c);
Bytes encode(const SummaryOffset& s);

// A malformed file: says what is wrong and where ("run.mcap: byte 1234: ...").
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads the fields of one record's content; a field that runs past the content's end throws
// FormatError naming the record, the field and the file offset.
class FieldReader {
 public:
  // `where` prefixes every error ("run.mcap: byte 1234: Channel record"); `base` is the file
  // offset of content[0].
  FieldReader(std::span<const std::uint8_t> content, std::string where, std::uint64_t base);
  std::uint8_t u8(const char* field);
  std::uint16_t u16(const char* field);
  std::uint32_t u32(const char* field);
  std::uint64_t u64(const char* field);
  std::string str(const char* field);
  std::map<std::string, std::string> str_map(const char* field);
  std::map<std::uint16_t, std::uint64_t> u16_u64_map(const char* field);
  std::span<const std::uint8_t> take(std::uint64_t n, const char* field);
  std::span<const std::uint8_t> rest() const { return content_.subspan(pos_); }
  std::uint64_t position() const { return pos_; }

 private:
  void need(std::uint64_t n, const char* field) const;
  std::span<const std::uint8_t> content_;
  std::string where_;
  std::uint64_t base_;
  std::uint64_t pos_ = 0;
};

Header decode_header(FieldReader& r);
Schema decode_schema(FieldReader& r);
Channel decode_channel(FieldReader& r);
Statistics decode_statistics(FieldReader& r);
ChunkIndex decode_chunk_index(FieldReader& r);

}  // namespace aben::mcap
