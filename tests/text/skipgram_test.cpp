#include "aben/text/skipgram.hpp"

#include <gtest/gtest.h>

#include "aben/text/special_tokens.hpp"
#include "aben/text/word_vocab.hpp"

namespace aben::text {
namespace {

// Two topics whose words never share a sentence.
std::vector<std::string> two_topic_corpus(int n) {
  const std::vector<std::string> kitchen = {"cup", "glass", "mug", "kettle", "spoon", "bottle"};
  const std::vector<std::string> animals = {"cat", "dog", "bird", "horse", "rabbit", "mouse"};
  std::vector<std::string> out;
  std::uint64_t x = 12345;
  auto next = [&] { return (x = x * 6364136223846793005ull + 1442695040888963407ull) >> 33; };
  for (int i = 0; i < n; ++i) {
    const auto& topic = i % 2 ? kitchen : animals;
    std::string s;
    for (int k = 0; k < 8; ++k) s += (k ? " " : "") + topic[next() % topic.size()];
    out.push_back(s);
  }
  return out;
}

SkipGramOptions small_options() {
  return {.dim = 16, .window = 3, .negatives = 4, .epochs = 5, .seed = 42, .subsample = 0};
}

TEST(WordVocab, SpecialsThenWordsByCountWithMinCount) {
  const Vocabulary v = build_word_vocab({"The cup, the GLASS.", "the cup", "a teapot"}, {.min_count = 2});
  EXPECT_EQ(v.tokens(),
            (std::vector<std::string>{"[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]", "the", "cup"}));
  // b, c (count 2) before a; cut at 7
  EXPECT_EQ(build_word_vocab({"b b a c c"}, {.min_count = 1, .max_size = 7}).tokens().back(), "c");
  EXPECT_THROW(build_word_vocab({"a"}, {.min_count = 1, .max_size = 3}), std::invalid_argument);
  EXPECT_THROW(build_word_vocab({"a"}, {.min_count = 0, .max_size = 0}), std::invalid_argument);
}

TEST(WordVocab, TokenizerMapsUnknownWordsToUnk) {
  const WordTokenizer tok(build_word_vocab({"bring the cup", "the glass"}));
  EXPECT_EQ(tok.tokenize("Bring the TEAPOT"), (std::vector<std::string>{"bring", "the", "[UNK]"}));
  const std::vector<int> ids = tok.encode("bring the teapot.");
  ASSERT_EQ(ids.size(), 4u);
  EXPECT_EQ(ids[2], tok.special().unk);
  EXPECT_EQ(ids[3], tok.special().unk);  // "." was never seen
  EXPECT_EQ(tok.decode(tok.encode("the cup")), "the cup");
  EXPECT_THROW(WordTokenizer(Vocabulary(std::vector<std::string>{"a"})), std::invalid_argument);
}

TEST(SkipGram, CoOccurringWordsEndUpCloserThanUnrelatedOnes) {
  const std::vector<std::string> corpus = two_topic_corpus(600);
  const WordTokenizer tok(build_word_vocab(corpus));
  const Eigen::MatrixXf e = train_skipgram(tok, corpus, small_options());
  ASSERT_EQ(e.rows(), 16);
  ASSERT_EQ(e.cols(), tok.vocab().size());
  const std::vector<std::string> kitchen = {"cup", "glass", "mug", "kettle", "spoon", "bottle"};
  const std::vector<std::string> animals = {"cat", "dog", "bird", "horse", "rabbit", "mouse"};
  double within = 0, across = 0;
  int nw = 0, na = 0;
  for (const auto& a : kitchen)
    for (const auto& b : kitchen)
      if (a < b) within += embedding_cosine(e, tok.vocab().id(a), tok.vocab().id(b)), ++nw;
  for (const auto& a : animals)
    for (const auto& b : animals)
      if (a < b) within += embedding_cosine(e, tok.vocab().id(a), tok.vocab().id(b)), ++nw;
  for (const auto& a : kitchen)
    for (const auto& b : animals) across += embedding_cosine(e, tok.vocab().id(a), tok.vocab().id(b)), ++na;
  within /= nw;
  across /= na;
  EXPECT_GT(within, across + 0.3) << "within-topic cosine " << within << ", across " << across;
  // Every single word is nearer to all of its own topic than to any word of the other topic on average.
  for (const auto& a : kitchen) {
    double same = 0, other = 0;
    for (const auto& b : kitchen)
      if (a != b) same += embedding_cosine(e, tok.vocab().id(a), tok.vocab().id(b)) / 5;
    for (const auto& b : animals) other += embedding_cosine(e, tok.vocab().id(a), tok.vocab().id(b)) / 6;
    EXPECT_GT(same, other) << a;
  }
}

TEST(SkipGram, DeterministicForASeed) {
  const std::vector<std::string> corpus = two_topic_corpus(60);
  const WordTokenizer tok(build_word_vocab(corpus));
  SkipGramOptions o = small_options();
  o.subsample = 1e-2;
  const Eigen::MatrixXf a = train_skipgram(tok, corpus, o);
  EXPECT_EQ(a, train_skipgram(tok, corpus, o));
  o.seed = 43;
  EXPECT_NE(a, train_skipgram(tok, corpus, o));
}

TEST(SkipGram, PositionalSignatureAndErrors) {
  const std::vector<std::vector<int>> ids = {{0, 1, 2}, {2, 1, 0}};
  const Eigen::MatrixXf e = train_skipgram(ids, 4, 8, 2, 3, 2, 7);
  EXPECT_EQ(e.rows(), 8);
  EXPECT_EQ(e.cols(), 4);
  EXPECT_TRUE(e.allFinite());
  EXPECT_LE(e.col(3).cwiseAbs().maxCoeff(), 0.5f / 8);  // never seen: keeps its initial vector
  EXPECT_THROW(train_skipgram({{0, 5}}, 4, 8, 2, 3, 2, 7), std::invalid_argument);
  EXPECT_THROW(train_skipgram(ids, 4, 0, 2, 3, 2, 7), std::invalid_argument);
  EXPECT_THROW(train_skipgram(ids, 4, 8, 0, 3, 2, 7), std::invalid_argument);
  EXPECT_THROW(train_skipgram(ids, 4, 8, 2, 0, 2, 7), std::invalid_argument);
  EXPECT_THROW(embedding_cosine(e, 0, 4), std::out_of_range);
}

}  // namespace
}  // namespace aben::text
