#include "aben/metrics/tokenizer.hpp"

#include <gtest/gtest.h>

namespace aben::metrics {
namespace {

using V = std::vector<std::string>;

TEST(Tokenizer, LowercasesAndSplitsOnPunctuation) {
  EXPECT_EQ(tokenize("Kindly  grab, the SHORT yellow film."),
            (V{"kindly", "grab", "the", "short", "yellow", "film"}));
}

TEST(Tokenizer, KeepsHyphenBetweenAlnum) {
  EXPECT_EQ(tokenize("the x-ray film on the 2nd-floor"),
            (V{"the", "x-ray", "film", "on", "the", "2nd-floor"}));
  EXPECT_EQ(tokenize("a-b-c"), (V{"a-b-c"}));
}

TEST(Tokenizer, DropsHyphenWithoutTwoAlnumNeighbours) {
  EXPECT_EQ(tokenize("-start end- a--b a - b x-"), (V{"start", "end", "a", "b", "a", "b", "x"}));
  EXPECT_EQ(tokenize("-"), V{});
  EXPECT_EQ(tokenize("Coca-Cola"), (V{"coca-cola"}));
}

TEST(Tokenizer, DigitsAreTokenCharacters) {
  EXPECT_EQ(tokenize("lab 42, the 4th couch"), (V{"lab", "42", "the", "4th", "couch"}));
}

TEST(Tokenizer, NonAsciiBytesSeparate) {
  EXPECT_EQ(tokenize("caf\xc3\xa9 au lait"), (V{"caf", "au", "lait"}));
  EXPECT_EQ(tokenize("na\xc3\xafve"), (V{"na", "ve"}));
}

TEST(Tokenizer, EmptyAndPunctuationOnly) {
  EXPECT_TRUE(tokenize("").empty());
  EXPECT_TRUE(tokenize(" ... ?!").empty());
  EXPECT_EQ(normalize("  ...  "), "");
}

TEST(Tokenizer, NormalizeJoinsWithOneSpace) {
  EXPECT_EQ(normalize("Go  to the sofa\tand TAKE the yellow x-ray  film!"),
            "go to the sofa and take the yellow x-ray film");
}

}  // namespace
}  // namespace aben::metrics
