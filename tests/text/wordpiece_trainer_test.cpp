#include "aben/text/wordpiece_trainer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "aben/text/special_tokens.hpp"
#include "aben/text/tokenizer.hpp"

namespace aben::text {
namespace {

std::vector<std::string> corpus() {
  // Fetching instructions in the style of the data set, with the colour words the paper's
  // misspelling example needs ("gray", and "-ish" colours that teach "##is").
  const std::vector<std::string> colours = {"gray",    "bluish",    "pinkish", "reddish", "greenish",
                                            "whitish", "yellowish", "brown",   "black"};
  const std::vector<std::string> objects = {"cup", "glass", "bottle", "sponge", "teddy bear", "box", "doll"};
  const std::vector<std::string> places = {"on the shelf", "on the metal wagon", "in the box",
                                           "on the table"};
  std::vector<std::string> out;
  for (const auto& c : colours)
    for (const auto& o : objects)
      for (const auto& p : places) out.push_back("Bring me the " + c + " " + o + " " + p + ".");
  return out;
}

TEST(WordpieceTrainer, SpecialTokensFirstThenAlphabetThenMerges) {
  WordpieceTrainerOptions opt;
  opt.vocab_size = 120;
  const Vocabulary v = train_wordpiece(corpus(), opt);
  ASSERT_EQ(v.size(), 120);
  for (std::size_t i = 0; i < kSpecialTokens.size(); ++i)
    EXPECT_EQ(v.token(static_cast<int>(i)), kSpecialTokens[i]);
  const SpecialIds ids = special_ids(v);
  EXPECT_EQ(ids.pad, 0);
  EXPECT_EQ(ids.unk, 1);
  // Every character of the corpus and its ## form, "." included, nothing uppercase.
  for (std::string c : {"a", "b", "y", "t", "."}) {
    EXPECT_TRUE(v.contains(c)) << c;
    EXPECT_TRUE(v.contains("##" + c)) << c;
  }
  EXPECT_FALSE(v.contains("B"));
  // The alphabet is sorted: "." < "a" < ... and then the ## forms in the same order.
  EXPECT_LT(v.id("."), v.id("a"));
  EXPECT_LT(v.id("y"), v.id("##."));
  EXPECT_LT(v.id("##."), v.id("##a"));
  // Merged tokens come after the whole alphabet.
  const std::string first_merge = v.token(v.id("##y") + 1);
  EXPECT_GE(first_merge.size(), 2u);
  EXPECT_NE(first_merge, "##");
}

TEST(WordpieceTrainer, MisspelledWordSplitsIntoKnownSubwords) {
  WordpieceTrainerOptions opt;
  opt.vocab_size = 160;
  const Vocabulary v = train_wordpiece(corpus(), opt);
  ASSERT_TRUE(v.contains("gray"));
  ASSERT_TRUE(v.contains("##is"));
  const FullTokenizer tok{Vocabulary(v)};
  EXPECT_EQ(tok.tokenize("grayis"), (std::vector<std::string>{"gray", "##is"}));
  // Never [UNK] for a word of known characters, however it is spelled.
  for (const std::string w : {"blak", "grean", "shelfbox", "teddybear"}) {
    const auto t = tok.tokenize(w);
    EXPECT_EQ(std::count(t.begin(), t.end(), "[UNK]"), 0) << w;
    EXPECT_EQ(detokenize(t), w);
  }
  EXPECT_EQ(tok.tokenize("zq"), (std::vector<std::string>{"[UNK]"}));  // unseen characters
}

TEST(WordpieceTrainer, DeterministicAndIndependentOfSentenceOrder) {
  WordpieceTrainerOptions opt;
  opt.vocab_size = 150;
  const Vocabulary a = train_wordpiece(corpus(), opt);
  std::vector<std::string> shuffled = corpus();
  std::mt19937 rng(7);
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  const Vocabulary b = train_wordpiece(shuffled, opt);
  EXPECT_EQ(a.tokens(), b.tokens());
}

TEST(WordpieceTrainer, LikelihoodScorePrefersPairsThatOnlyOccurTogether) {
  // "q" is always followed by "##u": score(q, ##u) = 10 / (10 * 15) = 0.067. (x, ##e) is the
  // most frequent pair (50, what BPE would merge) but x and ##e also occur apart:
  // 50 / (60 * 60) = 0.014.
  std::map<std::string, std::int64_t> counts = {{"quu", 5}, {"qu", 5}, {"xer", 40}, {"xee", 10}, {"xrr", 10}};
  WordpieceTrainerOptions opt;
  opt.vocab_size = 5 + 2 * 5 + 1;  // one merge
  const Vocabulary v = train_wordpiece_from_counts(counts, opt);
  ASSERT_EQ(v.size(), opt.vocab_size);
  EXPECT_EQ(v.tokens().back(), "qu");
}

TEST(WordpieceTrainer, TiesGoToTheLexicographicallySmallestPair) {
  // "ab" and "cd" have the same score; "ab" is chosen first, then "cd".
  std::map<std::string, std::int64_t> counts = {{"cd", 3}, {"ab", 3}};
  WordpieceTrainerOptions opt;
  opt.vocab_size = 5 + 8 + 1;
  EXPECT_EQ(train_wordpiece_from_counts(counts, opt).tokens().back(), "ab");
  opt.vocab_size = 5 + 8 + 2;
  EXPECT_EQ(train_wordpiece_from_counts(counts, opt).tokens().back(), "cd");
}

TEST(WordpieceTrainer, StopsWhenNothingIsLeftToMergeAndKeepsTheAlphabet) {
  WordpieceTrainerOptions opt;
  opt.vocab_size = 1000;
  const Vocabulary v = train_wordpiece({"ab ab"}, opt);
  EXPECT_EQ(v.tokens(), (std::vector<std::string>{"[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]", "a", "b",
                                                  "##a", "##b", "ab"}));
  opt.vocab_size = 3;  // smaller than specials + alphabet: all kept
  EXPECT_EQ(train_wordpiece({"ab ab"}, opt).size(), 9);
}

TEST(WordpieceTrainer, MinCountAndOptionErrors) {
  const Vocabulary v = train_wordpiece({"cup cup zebra"}, {.vocab_size = 100, .min_word_count = 2});
  EXPECT_TRUE(v.contains("c"));
  EXPECT_FALSE(v.contains("z"));
  EXPECT_THROW(train_wordpiece({"a"}, {.vocab_size = 0, .min_word_count = 2}), std::invalid_argument);
  EXPECT_THROW(train_wordpiece({"a"}, {.vocab_size = 10, .min_word_count = 0}), std::invalid_argument);
}

TEST(WordpieceTrainer, SavedVocabularyReloadsAndTokenizesTheCorpusWithoutUnk) {
  WordpieceTrainerOptions opt;
  opt.vocab_size = 200;
  const Vocabulary v = train_wordpiece(corpus(), opt);
  const std::string path = (std::filesystem::temp_directory_path() / "aben_trained_vocab_test.txt").string();
  v.save(path);
  const FullTokenizer tok(path);
  EXPECT_EQ(tok.vocab().tokens(), v.tokens());
  for (const std::string& s : corpus()) {
    const auto ids = tok.encode(s);
    EXPECT_EQ(std::count(ids.begin(), ids.end(), 1), 0) << s;
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace aben::text
