#include "aben/text/subword_vectors.hpp"

#include <gtest/gtest.h>

namespace aben::text {
namespace {

// A small WordPiece vocabulary: the specials, two topics, and "##s" so plurals split.
Vocabulary topic_vocab() {
  return Vocabulary(std::vector<std::string>{"[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]", "cup", "glass",
                                             "mug", "kettle", "spoon", "bottle", "cat", "dog", "bird",
                                             "horse", "rabbit", "mouse", "##s", "unused"});
}
const std::vector<std::string> kKitchen = {"cup", "glass", "mug", "kettle", "spoon", "bottle"};
const std::vector<std::string> kAnimals = {"cat", "dog", "bird", "horse", "rabbit", "mouse"};

// Sentences from one topic each, words in random order, some plural ("cups" -> cup ##s).
std::vector<std::string> two_topic_corpus(int n) {
  std::vector<std::string> out;
  std::uint64_t x = 777;
  auto next = [&] { return (x = x * 6364136223846793005ull + 1442695040888963407ull) >> 33; };
  for (int i = 0; i < n; ++i) {
    const auto& topic = i % 2 ? kKitchen : kAnimals;
    std::string s;
    for (int k = 0; k < 8; ++k) s += (k ? " " : "") + topic[next() % topic.size()] + (next() % 4 ? "" : "s");
    out.push_back(s);
  }
  out.push_back("");  // dropped
  return out;
}

SkipGramOptions small_options() {
  return {.dim = 16, .window = 3, .negatives = 4, .epochs = 5, .seed = 7, .subsample = 0};
}

TEST(SubwordVectors, RelatedTokensEndUpCloserThanUnrelatedOnes) {
  const FullTokenizer tok(topic_vocab());
  const std::vector<std::string> corpus = two_topic_corpus(600);
  const SubwordVectors v = train_subword_vectors(tok, corpus, small_options());
  ASSERT_EQ(v.vectors.rows(), 16);
  ASSERT_EQ(v.vectors.cols(), tok.vocab().size());
  EXPECT_EQ(v.sentences, 600);
  // Every sentence is [CLS] + 8 words (+ "##s" for plurals) + [SEP].
  EXPECT_GT(v.tokens, 600 * 10);
  EXPECT_LT(v.tokens, 600 * 18);
  EXPECT_EQ(v.covered, tok.vocab().size() - 4);  // not [PAD] [UNK] [MASK] unused
  EXPECT_TRUE(v.occurs[static_cast<std::size_t>(tok.vocab().id("[CLS]"))]);
  EXPECT_FALSE(v.occurs[static_cast<std::size_t>(tok.vocab().id("unused"))]);
  // Each word's nearest neighbours are the other five of its topic.
  std::vector<bool> skip(v.occurs.size());
  for (std::size_t i = 0; i < skip.size(); ++i) skip[i] = !v.occurs[i];
  skip[static_cast<std::size_t>(tok.vocab().id("[CLS]"))] =
      skip[static_cast<std::size_t>(tok.vocab().id("[SEP]"))] =
          skip[static_cast<std::size_t>(tok.vocab().id("##s"))] = true;
  for (const auto* topic : {&kKitchen, &kAnimals})
    for (const std::string& word : *topic) {
      const auto near = nearest_neighbours(v.vectors, tok.vocab().id(word), 5, skip);
      ASSERT_EQ(near.size(), 5u);
      for (const auto& [id, cos] : near)
        EXPECT_NE(std::find(topic->begin(), topic->end(), tok.vocab().token(id)), topic->end())
            << word << " has neighbour " << tok.vocab().token(id) << " (" << cos << ") from the other topic";
    }
}

TEST(SubwordVectors, DeterministicForASeed) {
  const FullTokenizer tok(topic_vocab());
  const std::vector<std::string> corpus = two_topic_corpus(50);
  const SubwordVectors a = train_subword_vectors(tok, corpus, small_options());
  const SubwordVectors b = train_subword_vectors(tok, corpus, small_options());
  EXPECT_EQ(a.vectors, b.vectors);
  SkipGramOptions other = small_options();
  other.seed = 8;
  EXPECT_NE(a.vectors, train_subword_vectors(tok, corpus, other).vectors);
}

TEST(SubwordVectors, NearestNeighboursSortedAndChecked) {
  Eigen::MatrixXf e(2, 4);  // (dim, n)
  e << 1, 1, 0, -1,         //
      0, 0.1f, 1, 0;
  const auto near = nearest_neighbours(e, 0, 10);
  ASSERT_EQ(near.size(), 3u);
  EXPECT_EQ(near[0].first, 1);
  EXPECT_EQ(near[1].first, 2);
  EXPECT_NEAR(near[1].second, 0.0f, 1e-6);
  EXPECT_EQ(near[2].first, 3);
  EXPECT_NEAR(near[2].second, -1.0f, 1e-6);
  EXPECT_EQ(nearest_neighbours(e, 0, 1, {false, true, false, false})[0].first, 2);
  EXPECT_THROW(nearest_neighbours(e, 4, 1), std::out_of_range);
  EXPECT_THROW(nearest_neighbours(e, 0, 1, {true}), std::invalid_argument);
}

}  // namespace
}  // namespace aben::text
