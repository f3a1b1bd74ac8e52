#include "aben/mcap/records.hpp"

#include <cstdio>

namespace aben::mcap {

std::string opcode_name(std::uint8_t opcode) {
  switch (static_cast<Opcode>(opcode)) {
    case Opcode::kHeader:
      return "Header";
    case Opcode::kFooter:
      return "Footer";
    case Opcode::kSchema:
      return "Schema";
    case Opcode::kChannel:
      return "Channel";
    case Opcode::kMessage:
      return "Message";
    case Opcode::kChunk:
      return "Chunk";
    case Opcode::kMessageIndex:
      return "Message Index";
    case Opcode::kChunkIndex:
      return "Chunk Index";
    case Opcode::kAttachment:
      return "Attachment";
    case Opcode::kAttachmentIndex:
      return "Attachment Index";
    case Opcode::kStatistics:
      return "Statistics";
    case Opcode::kMetadata:
      return "Metadata";
    case Opcode::kMetadataIndex:
      return "Metadata Index";
    case Opcode::kSummaryOffset:
      return "Summary Offset";
    case Opcode::kDataEnd:
      return "Data End";
  }
  char text[16];
  std::snprintf(text, sizeof text, "opcode 0x%02x", opcode);
  return text;
}

RecordBuilder& RecordBuilder::u8(std::uint8_t v) {
  content_.push_back(v);
  return *this;
}
RecordBuilder& RecordBuilder::u16(std::uint16_t v) {
  for (int i = 0; i < 2; ++i) content_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  return *this;
}
RecordBuilder& RecordBuilder::u32(std::uint32_t v) {
  for (int i = 0; i < 4; ++i) content_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  return *this;
}
RecordBuilder& RecordBuilder::u64(std::uint64_t v) {
  for (int i = 0; i < 8; ++i) content_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  return *this;
}
RecordBuilder& RecordBuilder::str(std::string_view s) {
  u32(static_cast<std::uint32_t>(s.size()));
  content_.insert(content_.end(), s.begin(), s.end());
  return *this;
}
RecordBuilder& RecordBuilder::bytes(std::span<const std::uint8_t> b) {
  content_.insert(content_.end(), b.begin(), b.end());
  return *this;
}
RecordBuilder& RecordBuilder::str_map(const std::map<std::string, std::string>& m) {
  RecordBuilder entries;
  for (const auto& [k, v] : m) entries.str(k).str(v);
  u32(static_cast<std::uint32_t>(entries.content().size()));
  return bytes(entries.content());
}
RecordBuilder& RecordBuilder::u16_u64_map(const std::map<std::uint16_t, std::uint64_t>& m) {
  u32(static_cast<std::uint32_t>(m.size() * 10));
  for (const auto& [k, v] : m) u16(k).u64(v);
  return *this;
}

Bytes record(Opcode op, std::span<const std::uint8_t> content) {
  RecordBuilder b;
  b.u8(static_cast<std::uint8_t>(op)).u64(content.size()).bytes(content);
  return std::move(b.content());
}

Bytes encode(const Header& h) {
  RecordBuilder b;
  b.str(h.profile).str(h.library);
  return record(Opcode::kHeader, b.content());
}
Bytes encode(const Schema& s) {
  RecordBuilder b;
  b.u16(s.id).str(s.name).str(s.encoding).str(s.data);  // data: u32-prefixed bytes, as a string
  return record(Opcode::kSchema, b.content());
}
Bytes encode(const Channel& c) {
  RecordBuilder b;
  b.u16(c.id).u16(c.schema_id).str(c.topic).str(c.message_encoding).str_map(c.metadata);
  return record(Opcode::kChannel, b.content());
}
Bytes encode(const Statistics& s) {
  RecordBuilder b;
  b.u64(s.message_count)
      .u16(s.schema_count)
      .u32(s.channel_count)
      .u32(s.attachment_count)
      .u32(s.metadata_count)
      .u32(s.chunk_count)
      .u64(s.message_start_time)
      .u64(s.message_end_time)
      .u16_u64_map(s.channel_message_counts);
  return record(Opcode::kStatistics, b.content());
}
Bytes encode(const ChunkIndex& c) {
  RecordBuilder b;
  b.u64(c.message_start_time)
      .u64(c.message_end_time)
      .u64(c.chunk_start_offset)
      .u64(c.chunk_length)
      .u16_u64_map(c.message_index_offsets)
      .u64(c.message_index_length)
      .str(c.compression)
      .u64(c.compressed_size)
      .u64(c.uncompressed_size);
  return record(Opcode::kChunkIndex, b.content());
}
Bytes encode(const SummaryOffset& s) {
  RecordBuilder b;
  b.u8(s.group_opcode).u64(s.group_start).u64(s.group_length);
  return record(Opcode::kSummaryOffset, b.content());
}

FieldReader::FieldReader(std::span<const std::uint8_t> content, std::string where, std::uint64_t base)
    : content_(content), where_(std::move(where)), base_(base) {}

void FieldReader::need(std::uint64_t n, const char* field) const {
  const std::uint64_t left = content_.size() - pos_;
  if (n > left)
    throw FormatError(where_ + ": field '" + field + "' at byte " + std::to_string(base_ + pos_) + " needs " +
                      std::to_string(n) + " byte(s), only " + std::to_string(left) +
                      " left in the record (malformed record)");
}

std::span<const std::uint8_t> FieldReader::take(std::uint64_t n, const char* field) {
  need(n, field);
  auto s = content_.subspan(pos_, n);
  pos_ += n;
  return s;
}

std::uint8_t FieldReader::u8(const char* field) { return take(1, field)[0]; }
std::uint16_t FieldReader::u16(const char* field) {
  auto s = take(2, field);
  return static_cast<std::uint16_t>(s[0] | (s[1] << 8));
}
std::uint32_t FieldReader::u32(const char* field) {
  auto s = take(4, field);
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | s[i];
  return v;
}
std::uint64_t FieldReader::u64(const char* field) {
  auto s = take(8, field);
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | s[i];
  return v;
}
std::string FieldReader::str(const char* field) {
  const std::uint32_t n = u32(field);
  auto s = take(n, field);
  return std::string(s.begin(), s.end());
}
std::map<std::string, std::string> FieldReader::str_map(const char* field) {
  const std::uint32_t n = u32(field);
  const std::uint64_t at = base_ + pos_;
  FieldReader entries(take(n, field), where_ + ": map '" + field + "'", at);
  std::map<std::string, std::string> m;
  while (entries.position() < entries.content_.size()) {
    std::string k = entries.str(field);
    m[std::move(k)] = entries.str(field);
  }
  return m;
}
std::map<std::uint16_t, std::uint64_t> FieldReader::u16_u64_map(const char* field) {
  const std::uint32_t n = u32(field);
  const std::uint64_t at = base_ + pos_;
  FieldReader entries(take(n, field), where_ + ": map '" + field + "'", at);
  std::map<std::uint16_t, std::uint64_t> m;
  while (entries.position() < entries.content_.size()) {
    const std::uint16_t k = entries.u16(field);
    m[k] = entries.u64(field);
  }
  return m;
}

Header decode_header(FieldReader& r) {
  Header h;
  h.profile = r.str("profile");
  h.library = r.str("library");
  return h;
}
Schema decode_schema(FieldReader& r) {
  Schema s;
  s.id = r.u16("id");
  s.name = r.str("name");
  s.encoding = r.str("encoding");
  s.data = r.str("data");
  return s;
}
Channel decode_channel(FieldReader& r) {
  Channel c;
  c.id = r.u16("id");
  c.schema_id = r.u16("schema_id");
  c.topic = r.str("topic");
  c.message_encoding = r.str("message_encoding");
  c.metadata = r.str_map("metadata");
  return c;
}
Statistics decode_statistics(FieldReader& r) {
  Statistics s;
  s.message_count = r.u64("message_count");
  s.schema_count = r.u16("schema_count");
  s.channel_count = r.u32("channel_count");
  s.attachment_count = r.u32("attachment_count");
  s.metadata_count = r.u32("metadata_count");
  s.chunk_count = r.u32("chunk_count");
  s.message_start_time = r.u64("message_start_time");
  s.message_end_time = r.u64("message_end_time");
  s.channel_message_counts = r.u16_u64_map("channel_message_counts");
  return s;
}
ChunkIndex decode_chunk_index(FieldReader& r) {
  ChunkIndex c;
  c.message_start_time = r.u64("message_start_time");
  c.message_end_time = r.u64("message_end_time");
  c.chunk_start_offset = r.u64("chunk_start_offset");
  c.chunk_length = r.u64("chunk_length");
  c.message_index_offsets = r.u16_u64_map("message_index_offsets");
  c.message_index_length = r.u64("message_index_length");
  c.compression = r.str("compression");
  c.compressed_size = r.u64("compressed_size");
  c.uncompressed_size = r.u64("uncompressed_size");
  return c;
}

}  // namespace aben::mcap
