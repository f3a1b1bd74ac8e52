// The metrics against the reference implementations' values on the public golden cases
// (/work/shared/metrics-golden): pycocoevalcap for BLEU, ROUGE-L, CIDEr-D; NLTK 3.8 for METEOR.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "aben/metrics/caption_io.hpp"
#include "aben/metrics/corpus.hpp"
#include "aben/metrics/tokenizer.hpp"

namespace aben::metrics {
namespace {

const std::string kCases = ABEN_SHARED_DIR "/metrics-golden/cases_public.json";
const std::string kExpected = ABEN_SHARED_DIR "/metrics-golden/cases_public.expected.json";

nlohmann::json load_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  return nlohmann::json::parse(in);
}

class Golden : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    items_ = new std::vector<CaptionItem>(read_golden(kCases));
    expected_ = new nlohmann::json(load_json(kExpected));
    ScoreOptions opt;
    opt.per_item = true;
    opt.meteor = MeteorOptions::nltk();
    scores_ = new CorpusScores(score_corpus(*items_, opt));
  }
  static void TearDownTestSuite() {
    delete items_;
    delete expected_;
    delete scores_;
  }
  static std::vector<CaptionItem>* items_;
  static nlohmann::json* expected_;
  static CorpusScores* scores_;
};
std::vector<CaptionItem>* Golden::items_ = nullptr;
nlohmann::json* Golden::expected_ = nullptr;
CorpusScores* Golden::scores_ = nullptr;

TEST_F(Golden, ItemCountMatches) {
  ASSERT_EQ(items_->size(), (*expected_)["n_items"].get<std::size_t>());
  EXPECT_EQ(scores_->n_items, items_->size());
}

TEST_F(Golden, TokensMatchTheReferenceTokeniser) {
  for (const auto& p : (*expected_)["per_item"]) {
    const auto index = p["index"].get<std::size_t>();
    const auto& item = (*items_)[index];
    EXPECT_EQ(normalize(item.candidate), p["candidate_tokens"].get<std::string>()) << item.id;
    const auto refs = p["references_tokens"].get<std::vector<std::string>>();
    ASSERT_EQ(refs.size(), item.references.size());
    for (std::size_t k = 0; k < refs.size(); ++k)
      EXPECT_EQ(normalize(item.references[k]), refs[k]) << item.id;
  }
}

TEST_F(Golden, CorpusBleuRougeCiderWithin1e9) {
  const auto& corpus = (*expected_)["corpus"];
  for (const char* name : {"Bleu_1", "Bleu_2", "Bleu_3", "Bleu_4", "ROUGE_L", "CIDEr"}) {
    EXPECT_NEAR(scores_->get(name), corpus[name].get<double>(), 1e-9) << name;
  }
}

TEST_F(Golden, BleuCorpusStatsExact) {
  const auto& st = (*expected_)["bleu_corpus_stats"];
  EXPECT_EQ(scores_->bleu_stats.testlen, st["testlen"].get<long long>());
  EXPECT_EQ(scores_->bleu_stats.reflen, st["reflen"].get<long long>());
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(scores_->bleu_stats.guess[k], st["guess"][k].get<long long>()) << "guess " << k;
    EXPECT_EQ(scores_->bleu_stats.correct[k], st["correct"][k].get<long long>()) << "correct " << k;
  }
}

TEST_F(Golden, PerItemBleuRougeCiderWithin1e9) {
  ASSERT_EQ(scores_->items.size(), items_->size());
  for (const auto& p : (*expected_)["per_item"]) {
    const auto index = p["index"].get<std::size_t>();
    const auto& s = scores_->items[index];
    EXPECT_EQ(s.id, p["id"].get<std::string>());
    for (const char* name : {"Bleu_1", "Bleu_2", "Bleu_3", "Bleu_4", "ROUGE_L", "CIDEr"}) {
      EXPECT_NEAR(s.get(name), p[name].get<double>(), 1e-9) << s.id << " " << name;
    }
  }
}

TEST_F(Golden, NltkMeteorCorpusWithin1e9) {
  const double expected = (*expected_)["corpus"]["METEOR"].get<double>();
  EXPECT_NEAR(scores_->meteor, expected, 1e-9);
  std::printf("[ corpus METEOR nltk ] ours %.12f expected %.12f diff %.3g\n", scores_->meteor, expected,
              scores_->meteor - expected);
}

TEST_F(Golden, NltkMeteorPerItemWithin1e9) {
  double max_diff = 0.0;
  int exact = 0, total = 0;
  for (const auto& p : (*expected_)["per_item"]) {
    const auto index = p["index"].get<std::size_t>();
    const double ours = scores_->items[index].meteor, theirs = p["METEOR"].get<double>();
    const double d = std::abs(ours - theirs);
    max_diff = std::max(max_diff, d);
    ++total;
    if (d <= 1e-12) ++exact;
    if (d > 1e-9)
      std::printf("[ METEOR item %s ] ours %.12f expected %.12f\n", p["id"].get<std::string>().c_str(), ours,
                  theirs);
    EXPECT_NEAR(ours, theirs, 1e-9) << p["id"].get<std::string>();
  }
  std::printf("[ per-item METEOR nltk ] %d of %d within 1e-12, max |diff| %.3g\n", exact, total, max_diff);
}

TEST_F(Golden, DefaultMeteor15IsAScoreInRange) {
  ScoreOptions opt;  // METEOR 1.5 semantics
  const auto s = score_corpus(*items_, opt);
  EXPECT_EQ(s.meteor_variant, "1.5");
  EXPECT_GT(s.meteor, 0.3);
  EXPECT_LT(s.meteor, 1.0);
  std::printf("[ corpus METEOR 1.5 ] %.6f\n", s.meteor);
  // BLEU/ROUGE/CIDEr do not depend on the METEOR setting.
  EXPECT_EQ(s.bleu, scores_->bleu);
  EXPECT_EQ(s.cider, scores_->cider);
}

TEST_F(Golden, ThreadCountDoesNotChangeScores) {
  ScoreOptions one, two;
  one.threads = 1;
  two.threads = 2;
  one.per_item = two.per_item = true;
  const auto a = score_corpus(*items_, one), b = score_corpus(*items_, two);
  EXPECT_EQ(a.bleu, b.bleu);
  EXPECT_EQ(a.rouge_l, b.rouge_l);
  EXPECT_EQ(a.cider, b.cider);
  EXPECT_EQ(a.meteor, b.meteor);
  for (std::size_t i = 0; i < a.items.size(); ++i) EXPECT_EQ(a.items[i].meteor, b.items[i].meteor);
}

}  // namespace
}  // namespace aben::metrics
