// Hand-worked BLEU, ROUGE-L and CIDEr-D values and edge cases.
#include <gtest/gtest.h>

#include <cmath>

#include "aben/metrics/bleu.hpp"
#include "aben/metrics/cider.hpp"
#include "aben/metrics/corpus.hpp"
#include "aben/metrics/rouge.hpp"
#include "aben/metrics/tokenizer.hpp"

namespace aben::metrics {
namespace {

TokenizedItem item(const std::string& cand, const std::vector<std::string>& refs) {
  TokenizedItem t;
  t.candidate = tokenize(cand);
  for (const auto& r : refs) t.references.push_back(tokenize(r));
  return t;
}

TEST(Bleu, HandWorkedWithBrevityPenalty) {
  // 3 of 3 unigrams, 2/2 bigrams, 1/1 trigram, 0/0 4-grams; closest ref length 4.
  const auto r = bleu_score({item("the cat sat", {"the cat sat on"})}, 1);
  const double bp = std::exp(1.0 - 4.0 / 3.0);
  EXPECT_NEAR(r.per_item[0][0], bp, 1e-8);
  EXPECT_NEAR(r.per_item[0][1], bp, 1e-8);
  EXPECT_NEAR(r.per_item[0][2], bp, 1e-8);
  // p4 = tiny / small = 1e-6: (1 * 1 * 1 * 1e-6)^(1/4)
  EXPECT_NEAR(r.per_item[0][3], bp * std::pow(1e-6, 0.25), 1e-8);
  EXPECT_EQ(r.stats.testlen, 3);
  EXPECT_EQ(r.stats.reflen, 4);
  EXPECT_EQ(r.stats.guess, (std::array<std::int64_t, 4>{3, 2, 1, 0}));
  EXPECT_EQ(r.stats.correct, (std::array<std::int64_t, 4>{3, 2, 1, 0}));
}

TEST(Bleu, IdenticalCandidateScoresOne) {
  const auto r = bleu_score({item("bring me the blue glass", {"bring me the blue glass", "take a cup"})}, 1);
  for (double v : r.per_item[0]) EXPECT_NEAR(v, 1.0, 1e-8);
  for (double v : r.corpus) EXPECT_NEAR(v, 1.0, 1e-8);
}

TEST(Bleu, RepeatedWordsAreClipped) {
  const auto r = bleu_score({item("the the the the", {"the cat on the mat"})}, 1);
  EXPECT_EQ(r.stats.correct[0], 2);  // "the" appears twice in the reference
  EXPECT_EQ(r.stats.guess[0], 4);
  EXPECT_EQ(r.stats.correct[1], 0);
}

TEST(Bleu, ClosestReferenceLengthTiesGoToTheShorter) {
  // Candidate length 4; references of length 3 and 5 are equally close -> 3 (no penalty).
  const auto r = bleu_score({item("a b c d", {"a b c d e", "a b c"})}, 1);
  EXPECT_EQ(r.stats.reflen, 3);
  const auto s = bleu_score({item("a b c d", {"x y z w v u", "a b"})}, 1);
  EXPECT_EQ(s.stats.reflen, 2);  // |6-4| = |2-4|: the shorter wins
}

TEST(Bleu, EmptyCandidateScoresZero) {
  const auto r = bleu_score({item("...", {"take the cup"})}, 1);
  for (double v : r.per_item[0]) EXPECT_EQ(v, 0.0);
}

TEST(Rouge, HandWorkedLcs) {
  // LCS("a b c d", "a c d e f") = 3: P = 3/4, R = 3/5.
  const double p = 0.75, rc = 0.6, b2 = 1.44;
  const auto r = rouge_l_score({item("a b c d", {"a c d e f"})}, 1);
  EXPECT_NEAR(r.per_item[0], (1 + b2) * p * rc / (rc + b2 * p), 1e-12);
  EXPECT_NEAR(r.per_item[0], 0.6535714285714286, 1e-12);
}

TEST(Rouge, PrecisionAndRecallMaximisedSeparately) {
  // ref 1 gives P = 1 (LCS 2 of 2), R = 2/6; ref 2 gives P = 1/2, R = 1/1.
  const auto r = rouge_l_score({item("a b", {"a b c d e f", "a"})}, 1);
  const double p = 1.0, rc = 1.0;
  EXPECT_NEAR(r.per_item[0], (1 + 1.44) * p * rc / (rc + 1.44 * p), 1e-12);
}

TEST(Rouge, EmptyCandidateScoresZero) { EXPECT_EQ(rouge_l_score({item("", {"a b"})}, 1).per_item[0], 0.0); }

TEST(Cider, OneItemScoresZero) {
  const auto r = cider_d_score({item("bring me the cup", {"bring me the cup"})}, 1);
  EXPECT_EQ(r.corpus, 0.0);
  EXPECT_EQ(r.per_item[0], 0.0);
}

TEST(Cider, CandidateEqualToItsOnlyReferenceScoresTen) {
  // Disjoint vocabularies: every n-gram has df 1 and idf log(2); the vectors are equal.
  const auto r = cider_d_score({item("bring me the red cup", {"bring me the red cup"}),
                                item("open a green door now", {"walk to kitchen quickly please"})},
                               1);
  EXPECT_NEAR(r.per_item[0], 10.0, 1e-12);
  EXPECT_EQ(r.per_item[1], 0.0);
  EXPECT_NEAR(r.corpus, 5.0, 1e-12);
}

TEST(Cider, LengthPenaltyUsesBigramCountDifference) {
  // Candidate = reference + two extra unseen words: clipped numerators equal, penalty
  // e^(-(2^2)/72) on every n.
  const auto base = cider_d_score({item("bring me the red cup", {"bring me the red cup"}),
                                   item("open a green door now", {"walk to kitchen quickly please"})},
                                  1);
  const auto longer = cider_d_score({item("bring me the red cup xx yy", {"bring me the red cup"}),
                                     item("open a green door now", {"walk to kitchen quickly please"})},
                                    1);
  EXPECT_LT(longer.per_item[0], base.per_item[0]);
  EXPECT_GT(longer.per_item[0], 0.0);
}

TEST(Cider, EmptyCandidateScoresZero) {
  const auto r = cider_d_score({item("", {"bring me the cup"}), item("a b", {"c d"})}, 1);
  EXPECT_EQ(r.per_item[0], 0.0);
}

TEST(CiderDScorer, ScoresEachCandidateAsTheCorpusScoreDoes) {
  // The scorer's document frequencies are its references'; a candidate scored alone gets the
  // per-item value of a corpus holding it, unseen and repeated unseen words included.
  std::vector<TokenizedItem> items = {
      item("bring me the red cup", {"bring me the red cup on the table", "fetch the red cup"}),
      item("take the blue glass from the shelf", {"take the blue glass", "bring me the glass on the shelf"}),
      item("zz zz the cup yy", {"bring me the cup", "get the cup from the wagon", "the white cup"}),
      item("", {"open the door"})};
  const CiderResult corpus = cider_d_score(items, 1);
  std::vector<std::vector<std::vector<std::string>>> refs;
  for (const auto& it : items) refs.push_back(it.references);
  const CiderD scorer(refs);
  ASSERT_EQ(scorer.size(), items.size());
  for (std::size_t i = 0; i < items.size(); ++i)
    EXPECT_NEAR(scorer.score(i, items[i].candidate), corpus.per_item[i], 1e-12) << "item " << i;
  EXPECT_GT(scorer.score(0, tokenize("bring me the red cup on the table")),
            scorer.score(0, tokenize("fetch it")));
  EXPECT_THROW(scorer.score(items.size(), {}), std::out_of_range);
}

TEST(ScoreCorpus, OneToFiveReferences) {
  for (int k = 1; k <= 5; ++k) {
    CaptionItem it{"x", "bring me the blue glass", {}};
    for (int j = 0; j < k; ++j)
      it.references.push_back(j == 0 ? "bring me the blue glass" : "take the red cup " + std::to_string(j));
    ScoreOptions opt;
    opt.per_item = true;
    const auto s = score_corpus({it, {"y", "open the door", {"close the door"}}}, opt);
    EXPECT_NEAR(s.items[0].bleu[3], 1.0, 1e-8) << k;
    EXPECT_NEAR(s.items[0].rouge_l, 1.0, 1e-12) << k;
    EXPECT_NEAR(s.items[0].meteor, 1.0, 1e-12) << k;
    EXPECT_GT(s.items[0].cider, 0.0) << k;
  }
}

TEST(ScoreCorpus, EmptyCandidateScoresZeroEverywhere) {
  ScoreOptions opt;
  opt.per_item = true;
  for (const auto& m : {MeteorOptions::meteor15(), MeteorOptions::nltk()}) {
    opt.meteor = m;
    const auto s = score_corpus(
        {{"a", " ... ", {"bring the cup", "take the cup"}}, {"b", "open the door", {"open a door"}}}, opt);
    const auto& e = s.items[0];
    for (double v : e.bleu) EXPECT_EQ(v, 0.0);
    EXPECT_EQ(e.rouge_l, 0.0);
    EXPECT_EQ(e.cider, 0.0);
    EXPECT_EQ(e.meteor, 0.0);
  }
}

TEST(ScoreCorpus, ItemWithoutReferencesThrowsNamingIt) {
  try {
    score_corpus({{"ok", "a", {"a"}}, {"bad-id", "b", {}}});
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bad-id"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no references"), std::string::npos) << e.what();
  }
}

TEST(ScoreCorpus, GetByPycocoevalcapName) {
  const auto s = score_corpus({{"a", "a b c", {"a b c"}}, {"b", "d e", {"f g"}}});
  EXPECT_EQ(s.get("Bleu_1"), s.bleu[0]);
  EXPECT_EQ(s.get("CIDEr"), s.cider);
  EXPECT_THROW(s.get("SPICE"), std::invalid_argument);
  EXPECT_FALSE(s.referential_success.has_value());
}

}  // namespace
}  // namespace aben::metrics
