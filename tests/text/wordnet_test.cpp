#include "aben/text/wordnet.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "support/error_message.hpp"
#include "support/scratch_dir.hpp"

namespace aben::text {
namespace {

// Three synsets the way WordNet 3.0 writes them (licence header lines start with two spaces).
const char* kData =
    "  1 This software and database is being provided to you, the LICENSEE, by  \n"
    "  2 Princeton University under the following license.  \n"
    "03147509 06 n 01 cup 0 002 @ 03094503 n 0000 ~ 03063338 n 0000 | a small open container usually used "
    "for drinking; usually has a handle; \"he put the cup back in the saucer\"; \"the handle of the cup was "
    "missing\"  \n"
    "00373046 31 a 02 red 0 reddish 0 001 & 00377169 a 0000 | of a color at the end of the color spectrum  \n"
    "01835496 38 v 02 travel 0 go 1 002 @ 01849221 v 0000 + 00295701 n 0201 02 + 01 00 + 02 00 | change "
    "location; move; \"How fast does your new car go?\"; \"We travelled from Rome to Naples\" - Anon  \n"
    "01001689 00 s 01 long(a) 0 000 | a \"long\" and \"unclosed example  \n";

std::vector<WordNetSynset> parse(const std::string& text) {
  std::istringstream in(text);
  return parse_wordnet_data(in, "data.test");
}

std::string parse_error(const std::string& text) {
  return test::error_message<std::runtime_error>([&] { parse(text); });
}

TEST(WordNet, ParsesSynsetsIntoDefinitionsAndExamples) {
  const std::vector<WordNetSynset> s = parse(kData);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0].offset, 3147509);
  EXPECT_EQ(s[0].pos, 'n');
  EXPECT_EQ(s[0].words, std::vector<std::string>{"cup"});
  EXPECT_EQ(s[0].definition, "a small open container usually used for drinking; usually has a handle");
  EXPECT_EQ(s[0].examples, (std::vector<std::string>{"he put the cup back in the saucer",
                                                     "the handle of the cup was missing"}));
  EXPECT_EQ(s[1].words, (std::vector<std::string>{"red", "reddish"}));
  EXPECT_TRUE(s[1].examples.empty());
  // Verb frames are skipped; text after an example ("- Anon") is dropped.
  EXPECT_EQ(s[2].pos, 'v');
  EXPECT_EQ(s[2].definition, "change location; move");
  EXPECT_EQ(s[2].examples,
            (std::vector<std::string>{"How fast does your new car go?", "We travelled from Rome to Naples"}));
  // Adjective markers go; an unclosed quote runs to the end of the gloss.
  EXPECT_EQ(s[3].pos, 's');
  EXPECT_EQ(s[3].words, std::vector<std::string>{"long"});
  EXPECT_EQ(s[3].definition, "a");
  EXPECT_EQ(s[3].examples, (std::vector<std::string>{"long", "unclosed example"}));
}

TEST(WordNet, SentencesWithAndWithoutLemmasAndExamples) {
  const std::vector<WordNetSynset> s = parse(kData);
  const std::vector<std::string> all = wordnet_sentences(s);
  ASSERT_EQ(all.size(), 10u);
  EXPECT_EQ(all[0], "cup: a small open container usually used for drinking; usually has a handle");
  EXPECT_EQ(all[1], "he put the cup back in the saucer");
  EXPECT_EQ(all[3], "red, reddish: of a color at the end of the color spectrum");
  const std::vector<std::string> bare =
      wordnet_sentences(s, {.lemmas_in_definition = false, .examples = false});
  EXPECT_EQ(bare, (std::vector<std::string>{
                      "a small open container usually used for drinking; usually has a handle",
                      "of a color at the end of the color spectrum", "change location; move", "a"}));
}

TEST(WordNet, LemmaUnderscoresBecomeSpaces) {
  const auto s = parse("04381994 06 n 01 coffee_cup 0 000 | a cup from which coffee is drunk\n");
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].words, std::vector<std::string>{"coffee cup"});
}

TEST(WordNet, MalformedLinesNameFileAndLine) {
  const std::string good = "03147509 06 n 01 cup 0 000 | a container\n";
  EXPECT_EQ(parse_error(good + "03147510 06 n 01 cup 0 000 a container without a bar\n"),
            "data.test:2: no '|' before the gloss");
  EXPECT_EQ(parse_error("  licence\n" + good + "x3147509 06 n 01 cup 0 000 | g\n"),
            "data.test:3: synset offset 'x3147509' is not a number");
  EXPECT_EQ(parse_error("03147509 06 q 01 cup 0 000 | g\n"),
            "data.test:1: ss_type 'q' is not one of n v a s r");
  EXPECT_EQ(parse_error("03147509 06 n 02 cup 0 | g\n"), "data.test:1: missing word");
  EXPECT_EQ(parse_error("03147509 06 n 0g cup 0 000 | g\n"), "data.test:1: w_cnt '0g' is not a number");
  EXPECT_EQ(parse_error("03147509 06 n 01 cup 0 002 @ 03094503 n 0000 | g\n"),
            "data.test:1: missing pointer symbol");
  EXPECT_EQ(parse_error("03147509 06 n 01 cup 0 001 @ 03094503 k 0000 | g\n"),
            "data.test:1: pointer pos 'k' is not one of n v a s r");
  EXPECT_EQ(parse_error("03147509 06 n 01 cup 0 000 extra | g\n"),
            "data.test:1: unexpected field 'extra' before the gloss");
  EXPECT_EQ(parse_error("01835496 38 v 01 go 0 000 01 - 01 00 | g\n"),
            "data.test:1: a verb frame does not start with '+'");
}

TEST(WordNet, DictionaryFolderNeedsAllFourFiles) {
  const test::ScratchDir dir("aben_wordnet_test");
  dir.write("data.noun", "03147509 06 n 01 cup 0 000 | a container\n");
  dir.write("data.verb", "01835496 38 v 01 go 0 000 01 + 01 00 | move\n");
  dir.write("data.adj", "00373046 31 a 01 red 0 000 | of a color\n");
  const std::string missing =
      test::error_message<std::runtime_error>([&] { load_wordnet_dictionary(dir.path()); });
  EXPECT_NE(missing.find("no WordNet data file data.adv"), std::string::npos) << missing;
  dir.write("data.adv", "00001740 02 r 01 fast 0 000 | quickly\n");
  const auto s = load_wordnet_dictionary(dir.path());
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0].words[0], "cup");  // noun, verb, adj, adv
  EXPECT_EQ(s[3].words[0], "fast");
  dir.write("data.adj", "00373046 31 a 01 red 0 000 | of a color\n00373047 31 a 01 red 0\n");
  const std::string bad =
      test::error_message<std::runtime_error>([&] { load_wordnet_dictionary(dir.path()); });
  EXPECT_EQ(bad, (dir / "data.adj").string() + ":2: no '|' before the gloss");
}

}  // namespace
}  // namespace aben::text
