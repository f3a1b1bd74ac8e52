// SerializedReader and DecodedSample: the bytes a writer sent, with their encapsulation header,
// decode back to the value written; bytes that do not fit the type are refused.
#include "aben/dds/serialized.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>

#include "aben/dds/dds.hpp"
#include "sample_messages.hpp"

namespace aben::dds {
namespace {

using namespace std::chrono_literals;

std::vector<SerializedSample> take_serialized(const Participant& p, SerializedReader& reader, std::size_t n) {
  WaitSet ws(p);
  ws.attach(reader.data_condition(), 1);
  std::vector<SerializedSample> all;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (all.size() < n && std::chrono::steady_clock::now() < deadline) {
    ws.wait(deadline - std::chrono::steady_clock::now());
    for (auto& s : reader.take()) all.push_back(std::move(s));
  }
  return all;
}

TEST(Serialized, TakesTheWrittenBytesAndDecodesThemBack) {
  const std::string partition = "serialized-" + std::to_string(::getpid());
  Participant p;
  Topic<msg::FetchQuery> topic(p);
  Writer<msg::FetchQuery> writer(p, topic, qos_reliable_keep_all(), {partition});
  const auto* desc = RawTraits<aben_FetchQuery>::descriptor();
  SerializedReader reader(p, desc, std::string(topics::kFetchQuery.name), qos_reliable_keep_all(),
                          {partition});
  ASSERT_TRUE(writer.wait_for_readers(1, 5s));
  const auto before = dds_time();
  const msg::FetchQuery query = test::make_query(3);  // its image is random: made once
  writer.write(query);
  const auto got = take_serialized(p, reader, 1);
  ASSERT_EQ(got.size(), 1u);
  const auto& cdr = got[0].cdr;
  // @appendable top-level type: Cyclone writes XCDR2, D_CDR2_LE (0x0009), then the DHEADER.
  ASSERT_GT(cdr.size(), 8u);
  EXPECT_EQ(cdr[0], 0x00);
  EXPECT_EQ(cdr[1], 0x09);
  EXPECT_EQ(xcdr_version_of(cdr), 2);
  EXPECT_GE(got[0].source_time_ns, before);
  const std::uint32_t dheader =
      cdr[4] | (cdr[5] << 8) | (cdr[6] << 16) | (static_cast<std::uint32_t>(cdr[7]) << 24);
  EXPECT_EQ(dheader + 8 + (cdr[3] & 3u), cdr.size()) << "DHEADER counts the payload after it";

  const DecodedSample decoded(desc, cdr);
  test::expect_same(from_msg(*static_cast<const aben_FetchQuery*>(decoded.get())), query);
}

TEST(Serialized, RefusesBytesThatDoNotFitTheType) {
  const auto* desc = RawTraits<aben_RunControl>::descriptor();
  EXPECT_THROW(DecodedSample(desc, std::vector<std::uint8_t>{0x00, 0x01}), std::invalid_argument);
  EXPECT_THROW(DecodedSample(desc, std::vector<std::uint8_t>{0x12, 0x34, 0, 0, 1, 2, 3, 4}),
               std::invalid_argument);
  // XCDR2 whose DHEADER claims more bytes than there are.
  EXPECT_THROW(DecodedSample(desc, std::vector<std::uint8_t>{0x00, 0x09, 0, 0, 0xff, 0, 0, 0, 1, 0, 0, 0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace aben::dds
