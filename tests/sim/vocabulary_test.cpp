#include "aben/sim/vocabulary.hpp"

#include <gtest/gtest.h>

#include "aben/sim/referential.hpp"

namespace aben::sim {
namespace {

TEST(Vocabulary, KindColoursAreColours) {
  for (const auto& kind : object_kinds()) {
    EXPECT_FALSE(colours_of(kind).empty()) << kind;
    for (const auto& c : colours_of(kind)) EXPECT_GE(index_of(colours(), c), 0) << kind << ": " << c;
  }
  EXPECT_TRUE(colours_of("unicorn").empty());
}

TEST(Vocabulary, CategoriesComeFromTheKinds) {
  EXPECT_EQ(categories(), (std::vector<std::string>{"fruit", "toy"}));
  EXPECT_EQ(category_of("lemon"), "fruit");
  EXPECT_EQ(category_of("rubber duck"), "toy");
  EXPECT_EQ(category_of("cup"), "");
  EXPECT_TRUE(is_category("toy"));
  EXPECT_FALSE(is_category("cup"));
}

// The writer never makes a typo the reader cannot read.
TEST(Vocabulary, TheReaderReadsEveryLabelerTypo) {
  for (const auto& [word, typos] : labeler_typos())
    for (const auto& typo : typos) EXPECT_EQ(normalise_words(typo), normalise_words(word)) << typo;
}

}  // namespace
}  // namespace aben::sim
