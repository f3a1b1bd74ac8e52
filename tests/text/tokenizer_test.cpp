#include "aben/text/tokenizer.hpp"

#include <gtest/gtest.h>

#include "aben/text/unicode.hpp"

namespace aben::text {
namespace {

using Tokens = std::vector<std::string>;

Vocabulary small_vocab() {
  // The vocabulary of google-research/bert's tokenization_test.py, plus a few more.
  return Vocabulary(std::vector<std::string>{
      "[PAD]", "[UNK]",  "[CLS]",  "[SEP]", "[MASK]", "want", "##want", "##ed", "wa",   "un",    "runn",
      "##ing", ",",      ".",      "!",     "a",      "ab",   "abc",    "##d",  "##cd", "hello", "world",
      "cafe",  "\u676f", "\u5b50", "[",     "]",      "cl",   "##s",    "x",    "##x"});
}

TEST(BasicTokenizer, ReferenceExamples) {
  const BasicTokenizer lower(true);
  EXPECT_EQ(lower.tokenize(" \tHeLLo!how  \n Are yoU?  "), (Tokens{"hello", "!", "how", "are", "you", "?"}));
  EXPECT_EQ(lower.tokenize("H\u00e9llo"), (Tokens{"hello"}));
  const BasicTokenizer keep(false);
  EXPECT_EQ(keep.tokenize(" \tHeLLo!how  \n Are yoU?  "), (Tokens{"HeLLo", "!", "how", "Are", "yoU", "?"}));
  EXPECT_EQ(keep.tokenize("H\u00e9llo"), (Tokens{"H\u00e9llo"}));
}

TEST(BasicTokenizer, SplitsCjkIdeographsButNotKana) {
  const BasicTokenizer t;
  EXPECT_EQ(t.tokenize("bring\u676f\u5b50now"), (Tokens{"bring", "\u676f", "\u5b50", "now"}));
  EXPECT_EQ(t.tokenize("\u3053\u3093"), (Tokens{"\u3053\u3093"}));
}

TEST(BasicTokenizer, DropsControlCharactersAndNormalisesWhitespace) {
  const BasicTokenizer t;
  EXPECT_EQ(t.tokenize(std::string("a\0b", 3) + "\x01"
                                                "c\u200bd\ufffde"),
            (Tokens{"abcde"}));
  EXPECT_EQ(t.tokenize("one\u00a0two\u3000three\u2028four\r\nfive"),
            (Tokens{"one", "two", "three", "four", "five"}));
  EXPECT_EQ(t.tokenize(std::string("\0\x01\x02", 3)), Tokens{});
  EXPECT_EQ(t.tokenize(""), Tokens{});
}

TEST(BasicTokenizer, PunctuationAndAccents) {
  const BasicTokenizer t;
  EXPECT_EQ(t.tokenize("top-right,robot's (cup)"),
            (Tokens{"top", "-", "right", ",", "robot", "'", "s", "(", "cup", ")"}));
  EXPECT_EQ(t.tokenize("\u00bfD\u00f3nde\u2014est\u00e1?"),
            (Tokens{"\u00bf", "donde", "\u2014", "esta", "?"}));
  EXPECT_EQ(t.tokenize("45\u00b0 \u20ac5"), (Tokens{"45\u00b0", "\u20ac5"}));  // symbols are not punctuation
  EXPECT_EQ(t.tokenize("[CLS]"), (Tokens{"[", "cls", "]"}));
}

TEST(WordpieceTokenizer, ReferenceExamples) {
  const Vocabulary v = small_vocab();
  const WordpieceTokenizer wp(v);
  EXPECT_EQ(wp.tokenize(""), Tokens{});
  EXPECT_EQ(wp.tokenize("unwanted running"), (Tokens{"un", "##want", "##ed", "runn", "##ing"}));
  EXPECT_EQ(wp.tokenize("unwantedX running"), (Tokens{"[UNK]", "runn", "##ing"}));
}

TEST(WordpieceTokenizer, LongestMatchFirst) {
  const Vocabulary v = small_vocab();
  const WordpieceTokenizer wp(v);
  EXPECT_EQ(wp.tokenize("abcd"), (Tokens{"abc", "##d"}));  // not "ab ##cd"
  EXPECT_EQ(wp.tokenize("abd"), (Tokens{"ab", "##d"}));
  EXPECT_EQ(wp.tokenize("ax"), (Tokens{"a", "##x"}));
  EXPECT_EQ(wp.tokenize("d"), (Tokens{"[UNK]"}));  // "##d" does not start a word
}

TEST(WordpieceTokenizer, OverLongWordIsUnknownCountingCodePoints) {
  const Vocabulary v = small_vocab();
  const WordpieceTokenizer wp(v);
  const std::string x100(100, 'x');
  const Tokens t100 = wp.tokenize(x100);
  ASSERT_EQ(t100.size(), 100u);
  EXPECT_EQ(t100[0], "x");
  EXPECT_EQ(t100[99], "##x");
  EXPECT_EQ(wp.tokenize(x100 + "x"), (Tokens{"[UNK]"}));
  std::string cups;  // 100 three-byte code points: still within the limit
  for (int i = 0; i < 100; ++i) cups += "\u676f";
  EXPECT_EQ(wp.tokenize(cups).size(), 1u);  // "##杯" is not in the vocabulary -> one [UNK]
  const WordpieceTokenizer short_wp(v, "[UNK]", 3);
  EXPECT_EQ(short_wp.tokenize("abc abcd"), (Tokens{"abc", "[UNK]"}));
}

TEST(FullTokenizer, EndToEndWithIds) {
  const FullTokenizer tok(small_vocab());
  const Encoding e = tok.encode_with_tokens("UNwant\u00e9d,running! [CLS]");
  EXPECT_EQ(e.tokens, (Tokens{"un", "##want", "##ed", ",", "runn", "##ing", "!", "[", "cl", "##s", "]"}));
  EXPECT_EQ(e.ids, tok.convert_tokens_to_ids(e.tokens));
  EXPECT_EQ(tok.convert_ids_to_tokens(e.ids), e.tokens);
  EXPECT_EQ(tok.encode("\u676f\u5b50 caf\u00e9"), (std::vector<int>{23, 24, 22}));
  EXPECT_EQ(tok.encode("zebra"), (std::vector<int>{1}));
}

TEST(FullTokenizer, CopiesKeepWorking) {
  std::optional<FullTokenizer> a(std::in_place, small_vocab());
  const FullTokenizer b = *a;
  a.reset();
  EXPECT_EQ(b.tokenize("unwanted"), (Tokens{"un", "##want", "##ed"}));
}

TEST(FullTokenizer, ErrorsNameWhatWasWrong) {
  EXPECT_THROW(FullTokenizer(Vocabulary(std::vector<std::string>{"a", "b"})), std::invalid_argument);
  const FullTokenizer tok(small_vocab());
  EXPECT_THROW(tok.convert_tokens_to_ids({"want", "zebra"}), std::out_of_range);
  EXPECT_THROW(tok.convert_ids_to_tokens({0, 999}), std::out_of_range);
  EXPECT_THROW(FullTokenizer("/nonexistent/vocab.txt"), std::runtime_error);
}

TEST(Detokenize, JoinsContinuationsAndSkipsSpecials) {
  EXPECT_EQ(detokenize({"[CLS]", "un", "##want", "##ed", "runn", "##ing", "[SEP]", "[PAD]"}),
            "unwanted running");
  EXPECT_EQ(detokenize({"##ed", "x", "[UNK]"}), "ed x [UNK]");
  EXPECT_EQ(detokenize({"[CLS]", "a", "[SEP]"}, {.skip_special_tokens = false, .rejoin_punctuation = true}),
            "[CLS] a [SEP]");
  EXPECT_EQ(
      detokenize({"top", "-", "right", "."}, {.skip_special_tokens = true, .rejoin_punctuation = false}),
      "top - right .");
}

TEST(Detokenize, RejoinsPunctuation) {
  EXPECT_EQ(detokenize({"hello", ",", "world", "!"}), "hello, world!");
  EXPECT_EQ(detokenize({"the", "robot", "'", "s", "top", "-", "right", "cup"}), "the robot's top-right cup");
  EXPECT_EQ(detokenize({"(", "the", "red", "one", ")", "costs", "$", "3", ".", "50"}),
            "(the red one) costs $3.50");
  EXPECT_EQ(detokenize({"at", "3", ":", "45", ",", "then", "1", ",", "000", "items", "."}),
            "at 3:45, then 1,000 items.");
  EXPECT_EQ(detokenize({"cup", "-", "-", "glass"}), "cup - - glass");  // dashes not between words stay spaced
}

TEST(Detokenize, RoundTripsLowercaseAsciiSentencesThroughBertVocab) {
  const FullTokenizer tok(std::string(ABEN_SHARED_DIR) + "/bert/vocab-bert-base-uncased.txt");
  for (const std::string s :
       {"bring me the blue glass next to the teddy bear on the metal wagon.",
        "pick up the top-right object, please!", "put the robot's cup (the red one) on the second shelf.",
        "it costs $3.50 at 3:45; the sprayer is in the lower-left corner.",
        "move the sprayer to the topright object",
        "grayis pinkish bluish things are on the 2nd shelf? yes."}) {
    EXPECT_EQ(tok.decode(tok.encode(s)), s);
  }
}

TEST(UsedTokenIds, ASubVocabularyOfTheUsedTokensSplitsTheTextsTheSameWay) {
  const FullTokenizer full(small_vocab());
  const std::vector<std::string> texts = {"unwanted running", "abcd, hello!", "unknownword"};
  const std::vector<int> ids = used_token_ids(full, texts);
  // The five special tokens, then every piece used, in the vocabulary's order.
  const Tokens kept = full.convert_ids_to_tokens(ids);
  EXPECT_EQ(kept, (Tokens{"[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]", "##want", "##ed", "un", "runn",
                          "##ing", ",", "!", "abc", "##d", "hello"}));
  const FullTokenizer cut{Vocabulary(kept)};
  for (const auto& text : texts) EXPECT_EQ(cut.tokenize(text), full.tokenize(text)) << text;
  // "ab" + "##cd" would also spell "abcd", but greedy matching takes "abc" first in both.
  EXPECT_EQ(cut.tokenize("abcd"), (Tokens{"abc", "##d"}));
}

}  // namespace
}  // namespace aben::text
