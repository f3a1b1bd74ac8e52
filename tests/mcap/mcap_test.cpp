// aben_mcap: CRC32, a written file read back (records, chunks, indexes, summary), and files
// that are cut short or corrupt rejected with a message that says what and where.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "aben/mcap/crc32.hpp"
#include "aben/mcap/reader.hpp"
#include "aben/mcap/writer.hpp"
#include "support/scratch_dir.hpp"

namespace aben::mcap {
namespace {

using test::ScratchDir;

Bytes bytes_of(const std::string& s) { return Bytes(s.begin(), s.end()); }

Bytes read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), {});
}
void write_file(const std::filesystem::path& p, const Bytes& b) {
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<long>(b.size()));
}

std::uint64_t le64_at(const Bytes& b, std::uint64_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | b[at + static_cast<std::uint64_t>(i)];
  return v;
}

// The message a test writes as message `i`: a payload whose size and bytes depend on i.
Bytes payload(int i) {
  Bytes b(static_cast<std::size_t>(100 + 37 * i));
  for (std::size_t k = 0; k < b.size(); ++k)
    b[k] = static_cast<std::uint8_t>(k * 7 + static_cast<std::size_t>(i));
  return b;
}

struct Written {
  std::filesystem::path path;
  int messages = 0;
};

// Two schemas, three channels (one without messages), 40 messages in chunks of about 1 KiB.
Written write_sample(const ScratchDir& dir) {
  Written w{dir / "sample.mcap", 40};
  Writer writer(w.path, WriterOptions{"ros2", "aben test", 1024});
  const auto s1 = writer.add_schema("aben_msgs/msg/FetchQuery", "ros2msg", "string query_id\n");
  const auto s2 = writer.add_schema("aben::Instruction", "omgidl",
                                    "module aben { struct Instruction { string text; }; };");
  const auto a = writer.add_channel(s1, "/aben/fetch_query", "cdr", {{"offered_qos_profiles", ""}});
  const auto b = writer.add_channel(s2, "aben/instruction", "cdr");
  (void)writer.add_channel(s2, "aben/unused", "cdr");
  for (int i = 0; i < w.messages; ++i) {
    const Bytes p = payload(i);
    writer.write(i % 3 == 0 ? b : a, static_cast<std::uint32_t>(i), 1000 + 10 * static_cast<std::uint64_t>(i),
                 500 + static_cast<std::uint64_t>(i), p);
  }
  writer.finish();
  return w;
}

TEST(Crc32, MatchesTheCheckValueOfCrc32IsoHdlc) {
  EXPECT_EQ(crc32(bytes_of("123456789")), 0xCBF43926u);
  EXPECT_EQ(crc32({}), 0u);
  Crc32 pieces;  // incremental = one go
  pieces.update(bytes_of("1234"));
  pieces.update(bytes_of("56789"));
  EXPECT_EQ(pieces.value(), 0xCBF43926u);
}

TEST(McapRoundTrip, EveryRecordReadsBackAsWritten) {
  ScratchDir dir("mcap");
  const Written w = write_sample(dir);
  Reader reader(w.path);
  EXPECT_EQ(reader.header().profile, "ros2");
  EXPECT_EQ(reader.header().library, "aben test");
  ASSERT_EQ(reader.schemas().size(), 2u);
  EXPECT_EQ(reader.schemas().at(1).name, "aben_msgs/msg/FetchQuery");
  EXPECT_EQ(reader.schemas().at(1).encoding, "ros2msg");
  EXPECT_EQ(reader.schemas().at(2).data, "module aben { struct Instruction { string text; }; };");
  ASSERT_EQ(reader.channels().size(), 3u);
  EXPECT_EQ(reader.channels().at(1).topic, "/aben/fetch_query");
  EXPECT_EQ(reader.channels().at(1).metadata.at("offered_qos_profiles"), "");
  EXPECT_EQ(reader.channels().at(2).schema_id, 2);
  EXPECT_EQ(reader.schema_of(reader.channels().at(2))->name, "aben::Instruction");

  ASSERT_TRUE(reader.statistics());
  const Statistics& st = *reader.statistics();
  EXPECT_EQ(st.message_count, 40u);
  EXPECT_EQ(st.schema_count, 2);
  EXPECT_EQ(st.channel_count, 3u);
  EXPECT_EQ(st.message_start_time, 1000u);
  EXPECT_EQ(st.message_end_time, 1390u);
  EXPECT_EQ(st.channel_message_counts.at(1), 26u);
  EXPECT_EQ(st.channel_message_counts.at(2), 14u);
  EXPECT_EQ(st.channel_message_counts.at(3), 0u);
  EXPECT_GT(st.chunk_count, 5u);  // 1 KiB chunks: the data spans many
  EXPECT_EQ(reader.chunk_indexes().size(), st.chunk_count);

  int i = 0;
  const auto n = reader.for_each_message([&](const MessageView& m) {
    EXPECT_EQ(m.channel.topic, i % 3 == 0 ? "aben/instruction" : "/aben/fetch_query") << i;
    EXPECT_EQ(m.sequence, static_cast<std::uint32_t>(i));
    EXPECT_EQ(m.log_time, 1000 + 10 * static_cast<std::uint64_t>(i));
    EXPECT_EQ(m.publish_time, 500 + static_cast<std::uint64_t>(i));
    const Bytes want = payload(i);
    EXPECT_TRUE(std::equal(m.data.begin(), m.data.end(), want.begin(), want.end())) << i;
    ++i;
    return true;
  });
  EXPECT_EQ(n, 40u);
  EXPECT_EQ(i, 40);
}

TEST(McapRoundTrip, IndexesPointAtTheirRecords) {
  ScratchDir dir("mcap");
  const Written w = write_sample(dir);
  Reader reader(w.path);
  const Bytes file = read_file(w.path);
  std::uint64_t messages = 0, prev_end = 0;
  for (const auto& c : reader.chunk_indexes()) {
    ASSERT_LT(c.chunk_start_offset, file.size());
    EXPECT_EQ(file[c.chunk_start_offset], static_cast<std::uint8_t>(Opcode::kChunk));
    EXPECT_EQ(c.chunk_length, 9 + le64_at(file, c.chunk_start_offset + 1));
    EXPECT_EQ(c.compression, "");
    EXPECT_EQ(c.compressed_size, c.uncompressed_size);
    EXPECT_GE(c.message_start_time, prev_end);  // chunks in time order
    EXPECT_LE(c.message_start_time, c.message_end_time);
    prev_end = c.message_end_time;
    std::uint64_t index_bytes = 0;
    for (const auto& [channel, at] : c.message_index_offsets) {
      EXPECT_EQ(file[at], static_cast<std::uint8_t>(Opcode::kMessageIndex));
      EXPECT_EQ(file[at + 9] | (file[at + 10] << 8), channel);
      // the entries: (log_time, offset in the chunk's records) pairs, 16 bytes each
      const std::uint64_t entries = (file[at + 11] | (file[at + 12] << 8)) / 16;
      messages += entries;
      index_bytes += 9 + le64_at(file, at + 1);
    }
    EXPECT_EQ(index_bytes, c.message_index_length);
  }
  EXPECT_EQ(messages, 40u);
  // The file ends with the Footer and the magic; the summary offsets point into the summary.
  ASSERT_GE(file.size(), 37u);
  EXPECT_TRUE(std::equal(kMagic.begin(), kMagic.end(), file.end() - 8));
  EXPECT_EQ(file[file.size() - 8 - 29], static_cast<std::uint8_t>(Opcode::kFooter));
  const std::uint64_t summary_start = le64_at(file, file.size() - 8 - 20);
  const std::uint64_t offsets_start = le64_at(file, file.size() - 8 - 12);
  EXPECT_EQ(file[summary_start], static_cast<std::uint8_t>(Opcode::kSchema));
  EXPECT_EQ(file[offsets_start], static_cast<std::uint8_t>(Opcode::kSummaryOffset));
  EXPECT_EQ(file[summary_start - 13], static_cast<std::uint8_t>(Opcode::kDataEnd));  // Data End: 9 + 4 bytes
}

TEST(McapRoundTrip, AFileWithoutMessagesIsValid) {
  ScratchDir dir("mcap");
  { Writer writer(dir / "empty.mcap"); }  // the destructor finishes it
  Reader reader(dir / "empty.mcap");
  EXPECT_EQ(reader.header().profile, "ros2");
  EXPECT_TRUE(reader.channels().empty());
  ASSERT_TRUE(reader.statistics());
  EXPECT_EQ(reader.statistics()->message_count, 0u);
  EXPECT_EQ(reader.for_each_message([](const MessageView&) { return true; }), 0u);
  EXPECT_TRUE(has_mcap_magic(dir / "empty.mcap"));
  EXPECT_FALSE(has_mcap_magic(dir / "missing.mcap"));
}

// The message of the FormatError that reading `path` (open + every message) throws.
std::string read_error(const std::filesystem::path& path) {
  try {
    Reader reader(path);
    reader.for_each_message([](const MessageView&) { return true; });
  } catch (const FormatError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(McapRejects, ATruncatedFileSayingWhereItEnds) {
  ScratchDir dir("mcap");
  const Written w = write_sample(dir);
  const Bytes file = read_file(w.path);
  for (const std::size_t keep : {file.size() - 1, file.size() / 2, std::size_t{30}}) {
    write_file(dir / "cut.mcap", Bytes(file.begin(), file.begin() + static_cast<long>(keep)));
    const std::string e = read_error(dir / "cut.mcap");
    EXPECT_NE(e.find("truncated"), std::string::npos) << keep << ": " << e;
    EXPECT_NE(e.find(std::to_string(keep)), std::string::npos) << keep << ": " << e;  // where it ends
    EXPECT_NE(e.find("cut.mcap"), std::string::npos) << e;
  }
}

TEST(McapRejects, ACorruptChunkNamingTheChunkAndBothCrcs) {
  ScratchDir dir("mcap");
  const Written w = write_sample(dir);
  const auto chunk = Reader(w.path).chunk_indexes().at(2);
  Bytes file = read_file(w.path);
  file[chunk.chunk_start_offset + chunk.chunk_length - 5] ^= 0x40;  // a byte of the chunk's last message
  write_file(dir / "bad.mcap", file);
  const std::string e = read_error(dir / "bad.mcap");
  EXPECT_NE(e.find("byte " + std::to_string(chunk.chunk_start_offset) + ": Chunk record: CRC32"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("corrupt"), std::string::npos) << e;
}

TEST(McapRejects, ACorruptSummaryAndABadMagic) {
  ScratchDir dir("mcap");
  const Written w = write_sample(dir);
  Bytes file = read_file(w.path);
  const std::uint64_t summary_start = le64_at(file, file.size() - 8 - 20);
  Bytes summary_hit = file;
  summary_hit[summary_start + 20] ^= 1;
  write_file(dir / "summary.mcap", summary_hit);
  const std::string e = read_error(dir / "summary.mcap");
  EXPECT_NE(e.find("byte " + std::to_string(summary_start) + ": the summary section's CRC32"),
            std::string::npos)
      << e;

  Bytes not_mcap = file;
  not_mcap[1] = 'X';
  write_file(dir / "magic.mcap", not_mcap);
  EXPECT_NE(read_error(dir / "magic.mcap").find("byte 0: not an MCAP file"), std::string::npos);

  write_file(dir / "json.mcap", bytes_of("{\"topic\": \"aben/fetch_query\"}\n"));
  EXPECT_NE(read_error(dir / "json.mcap").find("not an MCAP file"), std::string::npos);
}

TEST(McapRejects, ADamagedMessageIndexThroughTheDataSectionCrc) {
  ScratchDir dir("mcap");
  const Written w = write_sample(dir);
  const auto chunk = Reader(w.path).chunk_indexes().at(1);
  Bytes file = read_file(w.path);
  file[chunk.message_index_offsets.begin()->second + 20] ^=
      0x01;  // an entry of a Message Index (not in a chunk)
  write_file(dir / "index.mcap", file);
  const std::string e = read_error(dir / "index.mcap");
  EXPECT_NE(e.find("Data End record: the data section's CRC32 is"), std::string::npos) << e;
}

TEST(McapReader, StopsWhenTheCallbackSaysSo) {
  ScratchDir dir("mcap");
  const Written w = write_sample(dir);
  Reader reader(w.path);
  int seen = 0;
  EXPECT_EQ(reader.for_each_message([&](const MessageView&) { return ++seen < 5; }), 5u);
  EXPECT_EQ(seen, 5);
}

// A file put together record by record: no summary (summary_start 0), so the reader finds the
// schemas and channels in the data section; `compression` names the chunk's compression.
Bytes hand_made_file(const std::string& compression) {
  Bytes file(kMagic.begin(), kMagic.end());
  auto append = [&](const Bytes& r) { file.insert(file.end(), r.begin(), r.end()); };
  append(encode(Header{"", "by hand"}));
  append(encode(Schema{1, "s", "ros2msg", "int32 x\n"}));
  append(encode(Channel{1, 1, "/top", "cdr", {}}));
  RecordBuilder message;
  message.u16(1).u32(7).u64(11).u64(10).bytes(bytes_of("outside"));
  append(record(Opcode::kMessage, message.content()));
  RecordBuilder inner;
  inner.u16(1).u32(8).u64(12).u64(12).bytes(bytes_of("inside"));
  const Bytes records = record(Opcode::kMessage, inner.content());
  RecordBuilder chunk;
  chunk.u64(12)
      .u64(12)
      .u64(records.size())
      .u32(crc32(records))
      .str(compression)
      .u64(records.size())
      .bytes(records);
  append(record(Opcode::kChunk, chunk.content()));
  RecordBuilder data_end;
  data_end.u32(0);
  append(record(Opcode::kDataEnd, data_end.content()));
  RecordBuilder footer;
  footer.u64(0).u64(0).u32(0);
  append(record(Opcode::kFooter, footer.content()));
  file.insert(file.end(), kMagic.begin(), kMagic.end());
  return file;
}

TEST(McapReader, AFileWithoutSummaryIsReadFromItsDataSection) {
  ScratchDir dir("mcap");
  write_file(dir / "plain.mcap", hand_made_file(""));
  Reader reader(dir / "plain.mcap");
  EXPECT_FALSE(reader.statistics());
  ASSERT_EQ(reader.channels().size(), 1u);
  std::vector<std::string> got;
  reader.for_each_message([&](const MessageView& m) {
    got.emplace_back(m.data.begin(), m.data.end());
    EXPECT_EQ(m.channel.topic, "/top");
    return true;
  });
  EXPECT_EQ(got, (std::vector<std::string>{"outside", "inside"}));
}

TEST(McapRejects, ACompressedChunkByName) {
  ScratchDir dir("mcap");
  write_file(dir / "zstd.mcap", hand_made_file("zstd"));
  const std::string e = read_error(dir / "zstd.mcap");
  EXPECT_NE(e.find("Chunk record: compression 'zstd' is not supported"), std::string::npos) << e;
}

}  // namespace
}  // namespace aben::mcap
