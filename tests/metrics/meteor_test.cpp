// METEOR: hand-worked values of the 1.5 setting and of the NLTK setting.
#include "aben/metrics/meteor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "aben/metrics/tokenizer.hpp"

namespace aben::metrics {
namespace {

const MeteorScorer& m15() {
  static MeteorScorer s(MeteorOptions::meteor15());
  return s;
}
const MeteorScorer& nltk() {
  static MeteorScorer s(MeteorOptions::nltk());
  return s;
}

double score(const MeteorScorer& m, const std::string& cand, const std::vector<std::string>& refs) {
  std::vector<std::vector<std::string>> r;
  for (const auto& x : refs) r.push_back(tokenize(x));
  return m.score_item(tokenize(cand), r);
}

// METEOR 1.5 English defaults.
constexpr double kAlpha = 0.85, kBeta = 0.20, kGamma = 0.60, kDelta = 0.75;

double fmean(double p, double r) { return p * r / (kAlpha * p + (1 - kAlpha) * r); }

TEST(Meteor15, FunctionWordListIsSortedAndUnique) {
  const auto words = meteor_function_words();
  EXPECT_TRUE(std::is_sorted(words.begin(), words.end()));
  EXPECT_EQ(std::adjacent_find(words.begin(), words.end()), words.end());
  EXPECT_TRUE(std::binary_search(words.begin(), words.end(), "the"));
  EXPECT_FALSE(std::binary_search(words.begin(), words.end(), "next"));  // spatial words are content
}

TEST(Meteor15, IdenticalSentenceScoresOne) {
  EXPECT_DOUBLE_EQ(score(m15(), "bring me the blue glass", {"bring me the blue glass"}), 1.0);
}

TEST(Meteor15, ExactMatchesWithChunkPenalty) {
  // Every word matches, in reverse order: 3 chunks of 1 over 3 matches -> frag 1.
  const double s = score(m15(), "cup red the", {"the red cup"});
  EXPECT_NEAR(s, 1.0 * (1 - kGamma * std::pow(1.0, kBeta)), 1e-12);
  // Two chunks over four matches: "red cup" + "on table" swapped.
  const double t = score(m15(), "red cup green table", {"green table red cup"});
  EXPECT_NEAR(t, 1.0 * (1 - kGamma * std::pow(2.0 / 4.0, kBeta)), 1e-12);
}

TEST(Meteor15, FunctionWordsWeighDelta) {
  // "cup" (content) matches; "the" / "a" (function words) do not.
  // P = R = delta / (delta + (1 - delta)); one chunk over one match -> frag 1.
  const double p = kDelta / (kDelta * 1 + (1 - kDelta) * 1);
  EXPECT_NEAR(score(m15(), "the cup", {"a cup"}), fmean(p, p) * (1 - kGamma), 1e-12);
  // Two content words, one matching: P = R = 1/2.
  EXPECT_NEAR(score(m15(), "red cup", {"big cup"}), fmean(0.5, 0.5) * (1 - kGamma), 1e-12);
}

TEST(Meteor15, StemMatchWeighsPointSix) {
  // Snowball: bottles, bottle -> bottl. "the" exact (function), "bottles" stem (content);
  // everything matched in one chunk -> no fragmentation penalty.
  EXPECT_EQ(m15().stem("bottles"), m15().stem("bottle"));
  const double p = (1.0 * (1 - kDelta) + 0.6 * kDelta) / (kDelta + (1 - kDelta));
  EXPECT_NEAR(score(m15(), "the bottles", {"the bottle"}), fmean(p, p), 1e-12);
}

TEST(Meteor15, SynonymMatchWeighsPointEight) {
  const double p = (1.0 * (1 - kDelta) + 0.8 * kDelta) / (kDelta + (1 - kDelta));
  EXPECT_NEAR(score(m15(), "the sofa", {"the couch"}), fmean(p, p), 1e-12);
  std::vector<MeteorMatch> matches;
  m15().align({"sofa"}, {"couch"}, &matches);
  ASSERT_EQ(matches.size(), 1u);
  EXPECT_EQ(matches[0].module, kModuleSynonym);
}

TEST(Meteor15, SynonymThroughMorphology) {
  // "sofas" -> sofa (noun rules) shares a synset with "couches" -> couch.
  std::vector<MeteorMatch> matches;
  m15().align({"sofas"}, {"couches"}, &matches);
  ASSERT_EQ(matches.size(), 1u);
  EXPECT_EQ(matches[0].module, kModuleSynonym);
}

TEST(Meteor15, AlignmentMinimisesChunks) {
  // "lid" can match reference position 0 or 3; only 3 keeps one chunk.
  std::vector<MeteorMatch> matches;
  const auto st = m15().align({"red", "cup", "lid"}, {"lid", "red", "cup", "lid"}, &matches);
  ASSERT_EQ(matches.size(), 3u);
  EXPECT_EQ(st.chunks, 1);
  EXPECT_EQ(matches[2].ref, 3);
  // The greedy NLTK order does not minimise chunks: from the last candidate word backwards
  // each takes the last free match, so "the"(3) -> ref 5 and "the"(0) -> ref 3:
  // (0,3) (1,1) (2,2) (3,5) (4,4) -> 4 chunks, where 1 is possible.
  std::vector<MeteorMatch> g;
  const auto sg =
      nltk().align({"the", "cup", "on", "the", "table"}, {"the", "cup", "on", "the", "table", "the"}, &g);
  EXPECT_EQ(sg.chunks, 4);
  const auto so =
      m15().align({"the", "cup", "on", "the", "table"}, {"the", "cup", "on", "the", "table", "the"});
  EXPECT_EQ(so.chunks, 1);
}

TEST(Meteor15, BeamFallbackWhenTheExactSearchRunsOutOfNodes) {
  MeteorOptions o = MeteorOptions::meteor15();
  o.search_node_limit = 2;
  MeteorScorer tiny(o);
  std::vector<MeteorMatch> matches;
  const auto st = tiny.align({"red", "cup", "lid"}, {"lid", "red", "cup", "lid"}, &matches);
  EXPECT_EQ(matches.size(), 3u);
  EXPECT_EQ(st.chunks, 1);
  // A long sentence with many repeated words: a valid one-to-one alignment of every word.
  std::vector<std::string> a, b;
  for (int k = 0; k < 15; ++k) {
    a.insert(a.end(), {"the", "cup"});
    b.insert(b.end(), {k % 2 ? "the" : "cup", k % 3 ? "cup" : "the"});
  }
  const auto ls = m15().align(a, b, &matches);
  std::vector<char> used(b.size(), 0);
  for (const auto& mt : matches) {
    EXPECT_EQ(a[static_cast<std::size_t>(mt.test)], b[static_cast<std::size_t>(mt.ref)]);
    EXPECT_FALSE(used[static_cast<std::size_t>(mt.ref)]);
    used[static_cast<std::size_t>(mt.ref)] = 1;
  }
  const auto n_the = std::count(b.begin(), b.end(), "the");
  EXPECT_EQ(ls.test_matched,
            std::min<double>(15, static_cast<double>(n_the)) +
                std::min<double>(15, static_cast<double>(b.size()) - static_cast<double>(n_the)));
}

TEST(Meteor15, TiesGoToTheSmallestDistance) {
  std::vector<MeteorMatch> matches;
  m15().align({"cup"}, {"cup", "x", "cup"}, &matches);
  ASSERT_EQ(matches.size(), 1u);
  EXPECT_EQ(matches[0].ref, 0);
}

TEST(Meteor15, BestReferenceAndEmptyCandidate) {
  EXPECT_DOUBLE_EQ(score(m15(), "take the cup", {"open the door", "take the cup"}), 1.0);
  EXPECT_EQ(score(m15(), "", {"take the cup"}), 0.0);
  EXPECT_EQ(score(m15(), "take the cup", {"..."}), 0.0);
}

TEST(Meteor15, CorpusScoreFromSummedStatistics) {
  const std::vector<TokenizedItem> items = {{tokenize("red cup"), {tokenize("red cup")}},
                                            {tokenize("green table now"), {tokenize("blue chair later")}}};
  const auto r = m15().score(items, 1);
  EXPECT_DOUBLE_EQ(r.per_item[0], 1.0);
  EXPECT_EQ(r.per_item[1], 0.0);
  // Summed: 2 matches of 5 test words and of 5 reference words (all content), 1 chunk.
  const double p = 2.0 / 5.0;
  EXPECT_NEAR(r.corpus, fmean(p, p) * (1 - kGamma * std::pow(1.0 / 2.0, kBeta)), 1e-12);
  EXPECT_NE(r.corpus, 0.5);  // not the mean of the items
}

TEST(MeteorNltk, HandWorked) {
  // NLTK: P = R = 1 for one matched word of one; frag 1 -> (1 - 0.5) * 1.
  EXPECT_NEAR(score(nltk(), "bring", {"fetch"}), 0.5, 1e-15);  // WordNet synonym
  // Identical 4 words: frag 1/4 -> 1 - 0.5 * (1/4)^3.
  EXPECT_NEAR(score(nltk(), "take the red cup", {"take the red cup"}), 1 - 0.5 * std::pow(0.25, 3), 1e-15);
  // got -> get through verb.exc on the Porter stem.
  EXPECT_NEAR(score(nltk(), "got", {"get"}), 0.5, 1e-15);
  // Max over references.
  EXPECT_NEAR(score(nltk(), "cup", {"door", "cups"}), 0.5, 1e-15);
}

TEST(MeteorNltk, SynonymsAreLookedUpOnTheStem) {
  // "quickly" stems to "quickli", which WordNet does not know: no synonym match with "fast".
  EXPECT_EQ(score(nltk(), "quickly", {"fast"}), 0.0);
}

TEST(MeteorOptionsByName, KnownAndUnknown) {
  EXPECT_EQ(MeteorOptions::by_name("1.5").name, "1.5");
  EXPECT_EQ(MeteorOptions::by_name("nltk").alpha, 0.9);
  try {
    MeteorOptions::by_name("meteor2");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("meteor2"), std::string::npos);
  }
}

}  // namespace
}  // namespace aben::metrics
