#include "aben/mcap/reader.hpp"

#include <algorithm>
#include <cstdio>

#include "aben/mcap/crc32.hpp"

namespace aben::mcap {
namespace {

std::string hex32(std::uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08x", v);
  return text;
}

std::uint64_t le64(std::span<const std::uint8_t> b) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | b[static_cast<std::size_t>(i)];
  return v;
}

bool same(const Schema& a, const Schema& b) {
  return a.name == b.name && a.encoding == b.encoding && a.data == b.data;
}
bool same(const Channel& a, const Channel& b) {
  return a.schema_id == b.schema_id && a.topic == b.topic && a.message_encoding == b.message_encoding &&
         a.metadata == b.metadata;
}

}  // namespace

bool has_mcap_magic(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::uint8_t head[kMagic.size()] = {};
  in.read(reinterpret_cast<char*>(head), sizeof head);
  return in.gcount() == static_cast<std::streamsize>(sizeof head) &&
         std::equal(kMagic.begin(), kMagic.end(), head);
}

std::string Reader::at(std::uint64_t offset) const {
  return path_.string() + ": byte " + std::to_string(offset);
}

Bytes Reader::read_at(std::uint64_t offset, std::uint64_t n, const std::string& what) {
  if (offset > size_ || n > size_ - offset)
    throw FormatError(at(offset) + ": " + what + " needs " + std::to_string(n) +
                      " byte(s) but the file ends at byte " + std::to_string(size_) + " (truncated?)");
  Bytes b(n);
  in_.clear();
  in_.seekg(static_cast<std::streamoff>(offset));
  in_.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(n));
  if (!in_) throw std::runtime_error(at(offset) + ": read failed");
  return b;
}

Reader::Record Reader::read_record(std::uint64_t offset, const char* section) {
  const Bytes prefix = read_at(offset, kRecordPrefix, std::string("the record prefix (") + section + ")");
  Record r{prefix[0], offset, {}};
  const std::uint64_t length = le64(std::span(prefix).subspan(1));
  r.content =
      read_at(offset + kRecordPrefix, length,
              opcode_name(r.opcode) + " record of " + std::to_string(length) + " byte(s) (" + section + ")");
  return r;
}

Reader::Reader(const std::filesystem::path& path) : path_(path), in_(path, std::ios::binary) {
  if (!in_) throw std::runtime_error(path_.string() + ": cannot open (MCAP)");
  std::error_code ec;
  size_ = std::filesystem::file_size(path_, ec);
  if (ec) throw std::runtime_error(path_.string() + ": " + ec.message());
  if (size_ < kMagic.size() || read_at(0, kMagic.size(), "the magic") != Bytes(kMagic.begin(), kMagic.end()))
    throw FormatError(at(0) + ": not an MCAP file (it does not start with the magic \\x89MCAP0\\r\\n)");

  const Record head = read_record(kMagic.size(), "file header");
  if (head.opcode != static_cast<std::uint8_t>(Opcode::kHeader))
    throw FormatError(at(head.offset) + ": the first record is " + opcode_name(head.opcode) +
                      ", not the Header");
  FieldReader hr(head.content, at(head.offset) + ": Header record", head.offset + kRecordPrefix);
  header_ = decode_header(hr);
  first_data_offset_ = head.offset + kRecordPrefix + head.content.size();

  // The end: Footer (opcode, length 20, summary_start, summary_offset_start, summary_crc), magic.
  const std::uint64_t footer_size = kRecordPrefix + kFooterContent;
  if (size_ < first_data_offset_ + footer_size + kMagic.size() ||
      read_at(size_ - kMagic.size(), kMagic.size(), "the trailing magic") !=
          Bytes(kMagic.begin(), kMagic.end()))
    throw FormatError(
        path_.string() + ": the file ends at byte " + std::to_string(size_) +
        " without the Footer and the trailing magic: it is truncated (a recording stopped before it "
        "finished?) or not a complete MCAP file");
  const std::uint64_t footer_offset = size_ - kMagic.size() - footer_size;
  const Bytes footer = read_at(footer_offset, footer_size, "the Footer");
  if (footer[0] != static_cast<std::uint8_t>(Opcode::kFooter) ||
      le64(std::span(footer).subspan(1)) != kFooterContent)
    throw FormatError(at(footer_offset) +
                      ": expected the Footer record (opcode 0x02, length 20) before the trailing "
                      "magic, found " +
                      opcode_name(footer[0]) + " of length " +
                      std::to_string(le64(std::span(footer).subspan(1))));
  FieldReader fr{std::span(footer).subspan(kRecordPrefix), at(footer_offset) + ": Footer record",
                 footer_offset + kRecordPrefix};
  const std::uint64_t summary_start = fr.u64("summary_start");
  (void)fr.u64("summary_offset_start");
  const std::uint32_t summary_crc = fr.u32("summary_crc");

  if (summary_start == 0) {
    data_end_limit_ = footer_offset;
    scan_definitions();
  } else {
    if (summary_start < first_data_offset_ || summary_start > footer_offset)
      throw FormatError(at(footer_offset) + ": Footer: summary_start " + std::to_string(summary_start) +
                        " lies outside the file's records (bytes " + std::to_string(first_data_offset_) +
                        " to " + std::to_string(footer_offset) + ")");
    data_end_limit_ = summary_start;
    read_summary(summary_start, footer_offset, summary_crc);
  }
}

void Reader::add_schema(Schema s, std::uint64_t offset) {
  if (s.id == 0) return;  // "a Schema record with an id of zero is invalid and should be ignored"
  auto [it, inserted] = schemas_.try_emplace(s.id, s);
  if (!inserted && !same(it->second, s))
    throw FormatError(at(offset) + ": Schema " + std::to_string(s.id) + " ('" + s.name +
                      "') differs from an earlier Schema record with the same id");
}

void Reader::add_channel(Channel c, std::uint64_t offset) {
  if (c.schema_id != 0 && !schemas_.count(c.schema_id))
    throw FormatError(at(offset) + ": Channel " + std::to_string(c.id) + " ('" + c.topic +
                      "') refers to schema " + std::to_string(c.schema_id) +
                      ", which no Schema record before it defines");
  auto [it, inserted] = channels_.try_emplace(c.id, c);
  if (!inserted && !same(it->second, c))
    throw FormatError(at(offset) + ": Channel " + std::to_string(c.id) + " ('" + c.topic +
                      "') differs from an earlier Channel record with the same id");
}

void Reader::read_summary(std::uint64_t summary_start, std::uint64_t footer_offset,
                          std::uint32_t summary_crc) {
  const Bytes summary = read_at(summary_start, footer_offset - summary_start, "the summary section");
  if (summary_crc != 0) {
    Crc32 crc;
    crc.update(summary);
    crc.update(read_at(footer_offset, kRecordPrefix + 16, "the Footer"));
    if (crc.value() != summary_crc)
      throw FormatError(at(summary_start) + ": the summary section's CRC32 is " + hex32(crc.value()) +
                        ", the Footer says " + hex32(summary_crc) + ": the summary is corrupt");
  }
  std::uint64_t pos = 0;
  while (pos < summary.size()) {
    const std::uint64_t offset = summary_start + pos;
    if (summary.size() - pos < kRecordPrefix)
      throw FormatError(at(offset) +
                        ": a record prefix is cut off by the Footer (malformed summary section)");
    const std::uint8_t opcode = summary[pos];
    const std::uint64_t length = le64(std::span(summary).subspan(pos + 1));
    if (length > summary.size() - pos - kRecordPrefix)
      throw FormatError(at(offset) + ": " + opcode_name(opcode) + " record of " + std::to_string(length) +
                        " byte(s) runs into the Footer (malformed summary section)");
    FieldReader r{std::span(summary).subspan(pos + kRecordPrefix, length),
                  at(offset) + ": " + opcode_name(opcode) + " record (summary)", offset + kRecordPrefix};
    switch (static_cast<Opcode>(opcode)) {
      case Opcode::kSchema:
        add_schema(decode_schema(r), offset);
        break;
      case Opcode::kChannel:
        add_channel(decode_channel(r), offset);
        break;
      case Opcode::kStatistics:
        statistics_ = decode_statistics(r);
        break;
      case Opcode::kChunkIndex: {
        ChunkIndex c = decode_chunk_index(r);
        if (c.chunk_start_offset < first_data_offset_ || c.chunk_length > data_end_limit_ ||
            c.chunk_start_offset > data_end_limit_ - c.chunk_length)
          throw FormatError(
              at(offset) + ": Chunk Index points at bytes " + std::to_string(c.chunk_start_offset) + " to " +
              std::to_string(c.chunk_start_offset + c.chunk_length) + ", outside the data section");
        chunk_indexes_.push_back(std::move(c));
        break;
      }
      default:
        break;  // Summary Offsets, attachment and metadata indexes: not needed here
    }
    pos += kRecordPrefix + length;
  }
}

void Reader::walk_data(
    const std::function<bool(std::uint8_t, std::uint64_t, std::span<const std::uint8_t>)>& on_record) {
  Crc32 crc;  // of every byte before Data End, the magic and the Header included
  crc.update(read_at(0, first_data_offset_, "the magic and the Header"));
  std::uint64_t offset = first_data_offset_;
  while (offset < data_end_limit_) {
    const Record r = read_record(offset, "data section");
    const std::uint64_t end = offset + kRecordPrefix + r.content.size();
    if (end > data_end_limit_)
      throw FormatError(
          at(offset) + ": " + opcode_name(r.opcode) + " record of " + std::to_string(r.content.size()) +
          " byte(s) runs past the data section's end at byte " + std::to_string(data_end_limit_));
    const std::string where = at(offset) + ": " + opcode_name(r.opcode) + " record";
    if (r.opcode == static_cast<std::uint8_t>(Opcode::kDataEnd)) {
      FieldReader fr(r.content, where, offset + kRecordPrefix);
      const std::uint32_t stored = fr.u32("data_section_crc");
      if (stored != 0 && stored != crc.value())
        throw FormatError(where + ": the data section's CRC32 is " + hex32(crc.value()) + ", Data End says " +
                          hex32(stored) + ": the data section is corrupt");
      return;
    }
    RecordBuilder prefix;
    prefix.u8(r.opcode).u64(r.content.size());
    crc.update(prefix.content());
    crc.update(r.content);
    if (r.opcode == static_cast<std::uint8_t>(Opcode::kChunk)) {
      FieldReader fr(r.content, where, offset + kRecordPrefix);
      (void)fr.u64("message_start_time");
      (void)fr.u64("message_end_time");
      const std::uint64_t uncompressed_size = fr.u64("uncompressed_size");
      const std::uint32_t stored_crc = fr.u32("uncompressed_crc");
      const std::string compression = fr.str("compression");
      const std::uint64_t records_size = fr.u64("records");
      const std::uint64_t records_offset = offset + kRecordPrefix + fr.position();
      const auto records = fr.take(records_size, "records");
      if (!compression.empty())
        throw FormatError(where + ": compression '" + compression +
                          "' is not supported (aben reads uncompressed chunks; re-save it with `mcap "
                          "compress --compression none` or Foxglove)");
      if (uncompressed_size != records_size)
        throw FormatError(where + ": uncompressed_size " + std::to_string(uncompressed_size) +
                          " differs from the records' length " + std::to_string(records_size) +
                          " in an uncompressed chunk");
      if (stored_crc != 0 && crc32(records) != stored_crc)
        throw FormatError(where + ": CRC32 of the records is " + hex32(crc32(records)) + ", the chunk says " +
                          hex32(stored_crc) + ": the chunk is corrupt");
      std::uint64_t pos = 0;
      while (pos < records.size()) {
        const std::uint64_t inner = records_offset + pos;
        if (records.size() - pos < kRecordPrefix)
          throw FormatError(at(inner) +
                            ": a record prefix is cut off by the end of its chunk (chunk at byte " +
                            std::to_string(offset) + ")");
        const std::uint8_t opcode = records[pos];
        const std::uint64_t length = le64(records.subspan(pos + 1));
        if (length > records.size() - pos - kRecordPrefix)
          throw FormatError(at(inner) + ": " + opcode_name(opcode) + " record of " + std::to_string(length) +
                            " byte(s) runs past the end of its chunk (chunk at byte " +
                            std::to_string(offset) + ")");
        if (!on_record(opcode, inner, records.subspan(pos + kRecordPrefix, length))) return;
        pos += kRecordPrefix + length;
      }
    } else {
      if (!on_record(r.opcode, offset, r.content)) return;
    }
    offset = end;
  }
  throw FormatError(at(offset) + ": the data section ends without a Data End record (malformed file)");
}

void Reader::scan_definitions() {
  walk_data([&](std::uint8_t opcode, std::uint64_t offset, std::span<const std::uint8_t> content) {
    FieldReader r(content, at(offset) + ": " + opcode_name(opcode) + " record", offset + kRecordPrefix);
    if (opcode == static_cast<std::uint8_t>(Opcode::kSchema)) add_schema(decode_schema(r), offset);
    if (opcode == static_cast<std::uint8_t>(Opcode::kChannel)) add_channel(decode_channel(r), offset);
    return true;
  });
}

const Schema* Reader::schema_of(const Channel& c) const {
  const auto it = schemas_.find(c.schema_id);
  return it == schemas_.end() ? nullptr : &it->second;
}

std::uint64_t Reader::for_each_message(const std::function<bool(const MessageView&)>& on_message) {
  std::uint64_t n = 0;
  walk_data([&](std::uint8_t opcode, std::uint64_t offset, std::span<const std::uint8_t> content) {
    FieldReader r(content, at(offset) + ": " + opcode_name(opcode) + " record", offset + kRecordPrefix);
    if (opcode == static_cast<std::uint8_t>(Opcode::kSchema)) add_schema(decode_schema(r), offset);
    if (opcode == static_cast<std::uint8_t>(Opcode::kChannel)) add_channel(decode_channel(r), offset);
    if (opcode != static_cast<std::uint8_t>(Opcode::kMessage)) return true;
    const std::uint16_t channel_id = r.u16("channel_id");
    const std::uint32_t sequence = r.u32("sequence");
    const std::uint64_t log_time = r.u64("log_time");
    const std::uint64_t publish_time = r.u64("publish_time");
    const auto channel = channels_.find(channel_id);
    if (channel == channels_.end())
      throw FormatError(at(offset) + ": Message on channel " + std::to_string(channel_id) +
                        ", which no Channel record defines");
    ++n;
    return on_message(MessageView{channel->second, sequence, log_time, publish_time, r.rest()});
  });
  return n;
}

}  // namespace aben::mcap
