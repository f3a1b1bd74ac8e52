#include "aben/metrics/caption_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/scratch_dir.hpp"

namespace aben::metrics {
namespace {

namespace fs = std::filesystem;

class CaptionIo : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    return dir_.write(name, text).string();
  }
  aben::test::ScratchDir dir_{"aben_caption_io"};
};

TEST_F(CaptionIo, IntegerIdsAndItemsObject) {
  const auto p = read_predictions(write("p.json", R"({"items": [{"id": 7, "text": "take it"}]})"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].id, "7");
  EXPECT_EQ(p[0].candidate, "take it");
}

TEST_F(CaptionIo, SingleLineJsonLines) {
  const auto r = read_references(write("r.json", "{\"id\": \"a\", \"references\": [\"x\", \"y\"]}\n"));
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].references.size(), 2u);
}

TEST_F(CaptionIo, JoinKeepsPredictionOrderAndReportsUnusedReferences) {
  const auto p = read_predictions(
      write("p.jsonl", "{\"id\": \"b\", \"candidate\": \"B\"}\n{\"id\": \"a\", \"candidate\": \"A\"}\n"));
  const auto r = read_references(write("r.jsonl",
                                       "{\"id\": \"a\", \"references\": [\"ra\"]}\n"
                                       "{\"id\": \"c\", \"references\": [\"rc\"]}\n"
                                       "{\"id\": \"b\", \"references\": [\"rb\"]}\n"));
  std::vector<std::string> unused;
  const auto items = join_predictions(p, r, "r.jsonl", &unused);
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0].id, "b");
  EXPECT_EQ(items[0].references, std::vector<std::string>{"rb"});
  EXPECT_EQ(unused, std::vector<std::string>{"c"});
}

TEST_F(CaptionIo, WrongTypesAreNamed) {
  try {
    read_predictions(write("p.jsonl", "{\"id\": [1], \"candidate\": \"x\"}\n"));
    FAIL();
  } catch (const CaptionInputError& e) {
    EXPECT_NE(std::string(e.what()).find("p.jsonl:1: field \"id\" must be a string or an integer"),
              std::string::npos)
        << e.what();
  }
  try {
    read_references(write("r.json", R"([{"id": "a", "references": "just one"}])"));
    FAIL();
  } catch (const CaptionInputError& e) {
    EXPECT_NE(std::string(e.what()).find("field \"references\" must be a list of strings"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(read_golden((dir_ / "missing.json").string()), CaptionInputError);
  EXPECT_THROW(read_predictions(write("n.json", "42")), CaptionInputError);
}

// Found by fuzz_dataset (the same parser call): nlohmann throws out_of_range, not parse_error,
// for a number beyond double, and it escaped as an undocumented exception type.
TEST_F(CaptionIo, NumberBeyondDoubleIsMalformedJson) {
  for (const char* name : {"n.json", "n.jsonl"}) {
    try {
      read_golden(
          write(name, "{\"id\": \"a\", \"candidate\": \"c\", \"references\": [\"r\"], \"x\": 1e999}\n"));
      ADD_FAILURE() << name << ": accepted";
    } catch (const CaptionInputError& e) {
      EXPECT_NE(std::string(e.what()).find("malformed JSON"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
  // Two lines, the first with the overflowing number: neither a JSON document nor JSON Lines.
  EXPECT_THROW(read_golden(write("two.json", "{\"x\": 1e999}\n{\"id\": 1}\n")), CaptionInputError);
}

}  // namespace
}  // namespace aben::metrics
