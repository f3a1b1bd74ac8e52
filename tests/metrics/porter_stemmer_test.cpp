#include "aben/metrics/porter_stemmer.hpp"

#include <gtest/gtest.h>

#include <utility>
#include <vector>

namespace aben::metrics {
namespace {

TEST(PorterStemmerNltk, PorterVocabularyExamples) {
  const std::vector<std::pair<const char*, const char*>> cases = {
      {"caresses", "caress"},     {"ponies", "poni"},
      {"caress", "caress"},       {"cats", "cat"},
      {"feed", "feed"},           {"agreed", "agre"},
      {"plastered", "plaster"},   {"bled", "bled"},
      {"motoring", "motor"},      {"sing", "sing"},
      {"conflated", "conflat"},   {"troubled", "troubl"},
      {"sized", "size"},          {"hopping", "hop"},
      {"tanned", "tan"},          {"falling", "fall"},
      {"hissing", "hiss"},        {"fizzed", "fizz"},
      {"failing", "fail"},        {"filing", "file"},
      {"happy", "happi"},         {"relational", "relat"},
      {"conditional", "condit"},  {"rational", "ration"},
      {"valenci", "valenc"},      {"digitizer", "digit"},
      {"conformabli", "conform"}, {"radicalli", "radic"},
      {"differentli", "differ"},  {"vileli", "vile"},
      {"analogousli", "analog"},  {"vietnamization", "vietnam"},
      {"predication", "predic"},  {"operator", "oper"},
      {"feudalism", "feudal"},    {"decisiveness", "decis"},
      {"hopefulness", "hope"},    {"callousness", "callous"},
      {"formaliti", "formal"},    {"sensitiviti", "sensit"},
      {"sensibiliti", "sensibl"}, {"triplicate", "triplic"},
      {"formative", "form"},      {"formalize", "formal"},
      {"electriciti", "electr"},  {"electrical", "electr"},
      {"hopeful", "hope"},        {"goodness", "good"},
      {"revival", "reviv"},       {"allowance", "allow"},
      {"inference", "infer"},     {"airliner", "airlin"},
      {"gyroscopic", "gyroscop"}, {"adjustable", "adjust"},
      {"defensible", "defens"},   {"irritant", "irrit"},
      {"replacement", "replac"},  {"adjustment", "adjust"},
      {"dependent", "depend"},    {"adoption", "adopt"},
      {"communism", "commun"},    {"activate", "activ"},
      {"angulariti", "angular"},  {"homologous", "homolog"},
      {"effective", "effect"},    {"bowdlerize", "bowdler"},
      {"probate", "probat"},      {"rate", "rate"},
      {"cease", "ceas"},          {"controll", "control"},
      {"roll", "roll"},
  };
  for (const auto& [word, stem] : cases) EXPECT_EQ(porter_stem_nltk(word), stem) << word;
}

TEST(PorterStemmerNltk, NltkExtensions) {
  // Irregular forms, short words, four-letter -ies/-ied, y -> i only after a consonant.
  EXPECT_EQ(porter_stem_nltk("dying"), "die");
  EXPECT_EQ(porter_stem_nltk("lying"), "lie");
  EXPECT_EQ(porter_stem_nltk("skies"), "sky");
  EXPECT_EQ(porter_stem_nltk("news"), "news");
  EXPECT_EQ(porter_stem_nltk("dies"), "die");
  EXPECT_EQ(porter_stem_nltk("died"), "die");
  EXPECT_EQ(porter_stem_nltk("flies"), "fli");
  EXPECT_EQ(porter_stem_nltk("spied"), "spi");
  EXPECT_EQ(porter_stem_nltk("enjoy"), "enjoy");
  EXPECT_EQ(porter_stem_nltk("fly"), "fli");
  EXPECT_EQ(porter_stem_nltk("as"), "as");
  EXPECT_EQ(porter_stem_nltk("is"), "is");
  EXPECT_EQ(porter_stem_nltk("quickly"), "quickli");
  EXPECT_EQ(porter_stem_nltk("plates"), "plate");
  EXPECT_EQ(porter_stem_nltk("geology"), "geolog");
  EXPECT_EQ(porter_stem_nltk("x-ray"), "x-ray");
}

TEST(PorterStemmerNltk, LowercasesInput) { EXPECT_EQ(porter_stem_nltk("Running"), "run"); }

}  // namespace
}  // namespace aben::metrics
