#include "aben/text/vocab.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "aben/text/special_tokens.hpp"

namespace aben::text {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("aben_vocab_test_" + name)).string();
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

TEST(Vocabulary, IdIsLineNumberMinusOne) {
  const Vocabulary v = Vocabulary::parse("[PAD]\n[UNK]\nthe\n##s\n");
  ASSERT_EQ(v.size(), 4);
  EXPECT_EQ(v.id("[PAD]"), 0);
  EXPECT_EQ(v.id("the"), 2);
  EXPECT_EQ(v.token(3), "##s");
  EXPECT_EQ(v.find_continuation("s"), 3);
  EXPECT_FALSE(v.find_continuation("the").has_value());
}

TEST(Vocabulary, AcceptsLastLineWithoutNewlineAndStripsLikeBert) {
  const Vocabulary v = Vocabulary::parse("a\r\n  b \t\nc\u3000\n\nd");
  ASSERT_EQ(v.size(), 5);
  EXPECT_EQ(v.token(0), "a");
  EXPECT_EQ(v.token(1), "b");
  EXPECT_EQ(v.token(2), "c");
  EXPECT_EQ(v.token(3), "");  // an empty line is a token, as in BERT's load_vocab
  EXPECT_EQ(v.id("d"), 4);
}

TEST(Vocabulary, DuplicateTokenKeepsTheLastId) {
  const Vocabulary v = Vocabulary::parse("x\ny\nx\n");
  EXPECT_EQ(v.size(), 3);
  EXPECT_EQ(v.id("x"), 2);
  EXPECT_EQ(v.duplicate_count(), 1);
}

TEST(Vocabulary, SaveLoadRoundTrip) {
  const Vocabulary v(std::vector<std::string>{"[PAD]", "[UNK]", "caf\u00e9", "##\u00e9", "\u676f"});
  const std::string path = temp_path("roundtrip.txt");
  v.save(path);
  const Vocabulary w = Vocabulary::load(path);
  EXPECT_EQ(w.tokens(), v.tokens());
  std::filesystem::remove(path);
}

TEST(Vocabulary, SaveRejectsTokensThatCannotRoundTrip) {
  const std::string path = temp_path("bad.txt");
  EXPECT_THROW(Vocabulary(std::vector<std::string>{"a", ""}).save(path), std::invalid_argument);
  EXPECT_THROW(Vocabulary(std::vector<std::string>{"a b\n"}).save(path), std::invalid_argument);
  EXPECT_THROW(Vocabulary(std::vector<std::string>{" a"}).save(path), std::invalid_argument);
  std::filesystem::remove(path);
}

TEST(Vocabulary, LoadErrorsNameThePath) {
  try {
    Vocabulary::load("/nonexistent/vocab.txt");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/vocab.txt"), std::string::npos);
  }
  const std::string path = temp_path("empty.txt");
  write_file(path, "");
  EXPECT_THROW(Vocabulary::load(path), std::runtime_error);
  std::filesystem::remove(path);
}

TEST(Vocabulary, LookupErrorsNameTheTokenOrId) {
  const Vocabulary v(std::vector<std::string>{"a"});
  try {
    v.id("zebra");
    FAIL();
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("'zebra'"), std::string::npos);
  }
  try {
    v.token(7);
    FAIL();
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("7"), std::string::npos);
  }
  EXPECT_THROW(v.token(-1), std::out_of_range);
}

TEST(Vocabulary, SpecialIdsNameTheMissingToken) {
  const Vocabulary ok(std::vector<std::string>{"[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]"});
  const SpecialIds ids = special_ids(ok);
  EXPECT_EQ(ids.pad, 0);
  EXPECT_EQ(ids.unk, 1);
  EXPECT_EQ(ids.bos(), 2);
  EXPECT_EQ(ids.eos(), 3);
  EXPECT_EQ(ids.mask, 4);
  try {
    special_ids(Vocabulary(std::vector<std::string>{"[PAD]", "[UNK]", "[CLS]"}));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("[SEP]"), std::string::npos);
  }
}

TEST(Vocabulary, PythonStrip) {
  EXPECT_EQ(python_strip("  a b\u2028"), "a b");
  EXPECT_EQ(python_strip("\u00a0\u3000"), "");
  EXPECT_EQ(python_strip("##\u00e9"), "##\u00e9");
}

}  // namespace
}  // namespace aben::text
