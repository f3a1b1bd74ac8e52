#include "aben/text/sentence_codec.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace aben::text {
namespace {

// Specials first, as the trainers write them; "[PAD]" is deliberately not id 0 here, so that a
// codec that assumed numbers instead of looking them up would fail.
const std::vector<std::string> kTokens{"[UNK]", "[PAD]", "[CLS]", "[SEP]", "[MASK]", "bring",
                                       "me",    "the",   "spray", "##er",  "cup",    "blue"};

int id_of(const std::string& token) {
  for (std::size_t i = 0; i < kTokens.size(); ++i)
    if (kTokens[i] == token) return static_cast<int>(i);
  throw std::out_of_range(token);
}

TEST(SentenceCodec, WordPieceSplitsIntoSubwordsAndJoinsThemBack) {
  const SentenceCodec codec = SentenceCodec::from_model("wordpiece", kTokens);
  EXPECT_EQ(codec.kind(), SentenceCodec::Kind::kWordPiece);
  EXPECT_EQ(codec.kind_name(), "wordpiece");
  const std::vector<int> ids = codec.encode("Bring me the SPRAYER");
  EXPECT_EQ(ids,
            (std::vector<int>{id_of("bring"), id_of("me"), id_of("the"), id_of("spray"), id_of("##er")}));
  EXPECT_EQ(codec.tokens(ids), (std::vector<std::string>{"bring", "me", "the", "spray", "##er"}));
  EXPECT_EQ(codec.decode(ids), "bring me the sprayer");
  EXPECT_EQ(codec.vocab_size(), static_cast<int>(kTokens.size()));
}

TEST(SentenceCodec, WordKindKeepsWholeWordsAndMarksTheRestUnknown) {
  const SentenceCodec codec = SentenceCodec::from_model("word", kTokens);
  EXPECT_EQ(codec.kind(), SentenceCodec::Kind::kWord);
  EXPECT_EQ(codec.kind_name(), "word");
  EXPECT_EQ(codec.encode("bring the sprayer"),
            (std::vector<int>{id_of("bring"), id_of("the"), id_of("[UNK]")}));
  EXPECT_EQ(codec.decode({id_of("the"), id_of("blue"), id_of("cup")}), "the blue cup");
}

TEST(SentenceCodec, SpecialIdsAreLookedUpAndDroppedWhenDecoding) {
  const SentenceCodec codec = SentenceCodec::from_model("wordpiece", kTokens);
  EXPECT_EQ(codec.special().pad, id_of("[PAD]"));
  EXPECT_EQ(codec.special().unk, id_of("[UNK]"));
  EXPECT_EQ(codec.special().bos(), id_of("[CLS]"));
  EXPECT_EQ(codec.special().eos(), id_of("[SEP]"));
  EXPECT_EQ(codec.decode({id_of("[CLS]"), id_of("the"), id_of("cup"), id_of("[SEP]"), id_of("[PAD]")}),
            "the cup");
}

TEST(SentenceCodec, FromModelRejectsAnUnknownKindAndAnEmptyVocabulary) {
  try {
    SentenceCodec::from_model("sentencepiece", kTokens);
    FAIL() << "an unknown tokenizer kind was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sentencepiece"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SentenceCodec::from_model("wordpiece", {}), std::invalid_argument);
  // A vocabulary without the special tokens cannot frame a sentence.
  EXPECT_THROW(SentenceCodec::from_model("wordpiece", {"bring", "me"}), std::invalid_argument);
}

}  // namespace
}  // namespace aben::text
