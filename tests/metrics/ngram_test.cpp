#include "aben/metrics/ngram.hpp"

#include <gtest/gtest.h>

#include <map>
#include <random>

namespace aben::metrics {
namespace {

// Brute force: n-grams in first-occurrence order (by n, then position) with their counts.
std::vector<std::pair<std::vector<std::uint32_t>, int>> brute(const std::vector<std::uint32_t>& t) {
  std::vector<std::pair<std::vector<std::uint32_t>, int>> out;
  for (std::size_t k = 1; k <= 4; ++k) {
    for (std::size_t i = 0; i + k <= t.size(); ++i) {
      std::vector<std::uint32_t> g(t.begin() + static_cast<std::ptrdiff_t>(i),
                                   t.begin() + static_cast<std::ptrdiff_t>(i + k));
      bool found = false;
      for (auto& [h, c] : out)
        if (h == g) {
          ++c;
          found = true;
        }
      if (!found) out.push_back({g, 1});
    }
  }
  return out;
}

void check(const std::vector<std::uint32_t>& tokens) {
  const NGramCounts counts(tokens);
  const auto expected = brute(tokens);
  ASSERT_EQ(counts.entries().size(), expected.size());
  for (std::size_t e = 0; e < expected.size(); ++e) {
    const auto& entry = counts.entries()[e];
    ASSERT_EQ(entry.gram.n, expected[e].first.size()) << e;
    for (std::size_t j = 0; j < entry.gram.n; ++j) EXPECT_EQ(entry.gram.words[j], expected[e].first[j]);
    EXPECT_EQ(entry.count, expected[e].second);
    EXPECT_EQ(counts.find(entry.gram), static_cast<int>(e));
    EXPECT_EQ(counts.count(entry.gram), expected[e].second);
  }
  NGram absent;
  absent.n = 2;
  absent.words = {999999, 999999, 0, 0};
  EXPECT_EQ(counts.count(absent), 0);
}

TEST(NGramCounts, ShortSentenceMatchesBruteForce) { check({1, 2, 1, 2, 3, 1, 2, 3, 0}); }

TEST(NGramCounts, LongSentenceMatchesBruteForce) {
  std::mt19937 rng(3);
  std::vector<std::uint32_t> t(120);
  for (auto& x : t) x = std::uniform_int_distribution<std::uint32_t>(0, 6)(rng);
  check(t);
}

TEST(NGramCounts, EmptyAndSingleToken) {
  check({});
  check({7});
}

TEST(NGramIndex, DenseIdsThroughGrowth) {
  NGramIndex index(2);  // grows many times
  std::vector<NGram> grams;
  for (std::uint32_t a = 0; a < 40; ++a)
    for (std::uint8_t n = 1; n <= kMaxNGram; ++n) {
      NGram g;
      g.n = n;
      for (std::size_t j = 0; j < n; ++j) g.words[j] = a + static_cast<std::uint32_t>(j);
      grams.push_back(g);
    }
  for (std::size_t i = 0; i < grams.size(); ++i) EXPECT_EQ(index.intern(grams[i]), i);
  for (std::size_t i = 0; i < grams.size(); ++i) {
    EXPECT_EQ(index.intern(grams[i]), i);
    EXPECT_EQ(index.find(grams[i]), i);
  }
  EXPECT_EQ(index.size(), grams.size());
  NGram absent;
  absent.n = 2;  // (0, 0): never interned ((0, 1) was)
  EXPECT_EQ(index.find(absent), NGramIndex::kAbsent);
}

}  // namespace
}  // namespace aben::metrics
