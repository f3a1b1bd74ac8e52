#include "aben/mcap/writer.hpp"

#include <algorithm>
#include <stdexcept>

namespace aben::mcap {

Writer::Writer(const std::filesystem::path& path, WriterOptions options)
    : path_(path), options_(std::move(options)), out_(path, std::ios::binary | std::ios::trunc) {
  if (!out_) throw std::runtime_error(path_.string() + ": cannot open for writing (MCAP)");
  emit(kMagic);
  emit(encode(Header{options_.profile, options_.library}));
}

Writer::~Writer() {
  try {
    finish();
  } catch (...) {  // a destructor does not throw; finish() reports the error to who calls it
  }
}

void Writer::check_stream(const char* what) {
  if (!out_)
    throw std::runtime_error(path_.string() + ": write failed at byte " + std::to_string(offset_) + " (" +
                             what + ")");
}

void Writer::emit(std::span<const std::uint8_t> bytes) {
  out_.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  check_stream("MCAP record");
  if (in_data_)
    data_crc_.update(bytes);
  else
    summary_crc_.update(bytes);
  offset_ += bytes.size();
}

std::uint16_t Writer::add_schema(const std::string& name, const std::string& encoding,
                                 const std::string& data) {
  if (finished_) throw std::logic_error("mcap::Writer::add_schema after finish");
  if (schemas_.size() >= 0xFFFF) throw std::length_error(path_.string() + ": more than 65535 schemas");
  schemas_.push_back(Schema{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data});
  const Bytes r = encode(schemas_.back());
  chunk_.insert(chunk_.end(), r.begin(), r.end());
  ++statistics_.schema_count;
  return schemas_.back().id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, const std::string& topic,
                                  const std::string& message_encoding,
                                  const std::map<std::string, std::string>& metadata) {
  if (finished_) throw std::logic_error("mcap::Writer::add_channel after finish");
  if (schema_id > schemas_.size())
    throw std::invalid_argument("mcap::Writer::add_channel: no schema " + std::to_string(schema_id));
  if (channels_.size() >= 0xFFFF) throw std::length_error(path_.string() + ": more than 65535 channels");
  channels_.push_back(Channel{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, topic,
                              message_encoding, metadata});
  const Bytes r = encode(channels_.back());
  chunk_.insert(chunk_.end(), r.begin(), r.end());
  ++statistics_.channel_count;
  statistics_.channel_message_counts[channels_.back().id] = 0;
  return channels_.back().id;
}

void Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                   std::uint64_t publish_time, std::span<const std::uint8_t> data) {
  if (finished_) throw std::logic_error("mcap::Writer::write after finish");
  if (channel_id == 0 || channel_id > channels_.size())
    throw std::invalid_argument("mcap::Writer::write: no channel " + std::to_string(channel_id));
  RecordBuilder head;  // the Message record without its data, appended to the chunk in place
  head.u8(static_cast<std::uint8_t>(Opcode::kMessage))
      .u64(2 + 4 + 8 + 8 + data.size())
      .u16(channel_id)
      .u32(sequence)
      .u64(log_time)
      .u64(publish_time);
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  chunk_.insert(chunk_.end(), head.content().begin(), head.content().end());
  chunk_.insert(chunk_.end(), data.begin(), data.end());

  chunk_start_ = chunk_has_messages_ ? std::min(chunk_start_, log_time) : log_time;
  chunk_end_ = chunk_has_messages_ ? std::max(chunk_end_, log_time) : log_time;
  chunk_has_messages_ = true;
  Statistics& s = statistics_;
  s.message_start_time = s.message_count ? std::min(s.message_start_time, log_time) : log_time;
  s.message_end_time = s.message_count ? std::max(s.message_end_time, log_time) : log_time;
  ++s.message_count;
  ++s.channel_message_counts[channel_id];
  if (chunk_.size() >= options_.chunk_size) flush_chunk();
}

void Writer::flush_chunk() {
  if (chunk_.empty()) return;
  ChunkIndex index;
  index.message_start_time = chunk_has_messages_ ? chunk_start_ : 0;
  index.message_end_time = chunk_has_messages_ ? chunk_end_ : 0;
  index.chunk_start_offset = offset_;
  index.compression = "";
  index.compressed_size = chunk_.size();
  index.uncompressed_size = chunk_.size();

  RecordBuilder head;  // Chunk fields before `records`, then the records' u64 length
  head.u64(index.message_start_time)
      .u64(index.message_end_time)
      .u64(chunk_.size())
      .u32(crc32(chunk_))
      .str(index.compression)
      .u64(chunk_.size());
  RecordBuilder prefix;
  prefix.u8(static_cast<std::uint8_t>(Opcode::kChunk)).u64(head.content().size() + chunk_.size());
  emit(prefix.content());
  emit(head.content());
  emit(chunk_);
  index.chunk_length = offset_ - index.chunk_start_offset;

  const std::uint64_t indexes_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    RecordBuilder b;
    b.u16(channel).u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, at] : entries) b.u64(time).u64(at);
    index.message_index_offsets[channel] = offset_;
    emit(record(Opcode::kMessageIndex, b.content()));
  }
  index.message_index_length = offset_ - indexes_start;
  chunk_indexes_.push_back(std::move(index));
  ++statistics_.chunk_count;

  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

void Writer::finish() {
  if (finished_) return;
  flush_chunk();
  RecordBuilder data_end;
  data_end.u32(data_crc_.value());
  emit(record(Opcode::kDataEnd, data_end.content()));
  in_data_ = false;

  // The summary: one group per opcode, each indexed by a Summary Offset record.
  const std::uint64_t summary_start = offset_;
  std::vector<SummaryOffset> groups;
  auto group = [&](Opcode op, auto&& write_records) {
    const std::uint64_t start = offset_;
    write_records();
    if (offset_ > start)
      groups.push_back(SummaryOffset{static_cast<std::uint8_t>(op), start, offset_ - start});
  };
  group(Opcode::kSchema, [&] {
    for (const auto& s : schemas_) emit(encode(s));
  });
  group(Opcode::kChannel, [&] {
    for (const auto& c : channels_) emit(encode(c));
  });
  group(Opcode::kStatistics, [&] { emit(encode(statistics_)); });
  group(Opcode::kChunkIndex, [&] {
    for (const auto& c : chunk_indexes_) emit(encode(c));
  });
  const std::uint64_t summary_offset_start = offset_;
  for (const auto& g : groups) emit(encode(g));

  RecordBuilder footer;  // the summary CRC covers the Footer's bytes up to the CRC itself
  footer.u8(static_cast<std::uint8_t>(Opcode::kFooter))
      .u64(kFooterContent)
      .u64(summary_start)
      .u64(summary_offset_start);
  emit(footer.content());
  RecordBuilder crc;
  crc.u32(summary_crc_.value());
  emit(crc.content());
  emit(kMagic);
  out_.flush();
  check_stream("flush");
  out_.close();
  finished_ = true;
}

}  // namespace aben::mcap
