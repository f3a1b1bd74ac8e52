#include "aben/metrics/wordnet.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace aben::metrics {
namespace {

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

const WordNet& wn() { return *WordNet::shared(); }

TEST(WordNet, LoadsTheWholeIndex) { EXPECT_GT(wn().lemma_count(), 140000u); }

TEST(WordNet, MorphyAppliesSuffixRules) {
  EXPECT_EQ(wn().morphy("plates", WordNet::kNoun), std::vector<std::string>{"plate"});
  EXPECT_EQ(wn().morphy("boxes", WordNet::kNoun), std::vector<std::string>{"box"});
  EXPECT_TRUE(contains(wn().morphy("taking", WordNet::kVerb), "take"));
  EXPECT_TRUE(wn().morphy("qwertyzz", WordNet::kNoun).empty());
}

TEST(WordNet, MorphyUsesExceptionLists) {
  EXPECT_TRUE(contains(wn().morphy("got", WordNet::kVerb), "get"));
  EXPECT_TRUE(contains(wn().morphy("better", WordNet::kAdj), "good"));
  EXPECT_TRUE(contains(wn().morphy("mice", WordNet::kNoun), "mouse"));
}

TEST(WordNet, SynonymsShareASynset) {
  bool found = false;
  for (auto id : wn().synsets("couch")) found = found || contains(wn().lemma_names(id), "sofa");
  EXPECT_TRUE(found);
}

TEST(WordNet, LemmaNamesDropAdjectiveMarkers) {
  // "galore" is marked "(ip)" (immediately postnominal) in data.adj.
  bool seen = false;
  for (auto id : wn().synsets("galore")) {
    for (const auto& name : wn().lemma_names(id)) {
      EXPECT_EQ(name.find('('), std::string::npos) << name;
      seen = seen || name == "galore";
    }
  }
  EXPECT_TRUE(seen);
}

TEST(WordNet, MissingFolderThrowsNamingTheFile) {
  try {
    WordNet bad("/nonexistent-wordnet");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-wordnet/index.noun"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace aben::metrics
