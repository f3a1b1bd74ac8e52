// Every case of /work/shared/bert/wordpiece_public.json, made by google-research/bert's
// FullTokenizer(vocab-bert-base-uncased.txt, do_lower_case=True): tokens and ids must match.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "aben/text/tokenizer.hpp"

namespace aben::text {
namespace {

const std::string kShared = ABEN_SHARED_DIR;

nlohmann::json load_cases() {
  std::ifstream in(kShared + "/bert/wordpiece_public.json");
  if (!in) throw std::runtime_error("cannot open " + kShared + "/bert/wordpiece_public.json");
  return nlohmann::json::parse(in);
}

TEST(WordpieceGolden, ReproducesEveryReferenceCaseTokensAndIds) {
  const nlohmann::json cases = load_cases();
  const FullTokenizer tok(kShared + "/bert/vocab-bert-base-uncased.txt");
  ASSERT_EQ(tok.vocab().size(), 30522);
  ASSERT_GE(cases.at("items").size(), 100u);
  int failures = 0;
  for (const auto& item : cases.at("items")) {
    const std::string text = item.at("text");
    const auto want_tokens = item.at("tokens").get<std::vector<std::string>>();
    const auto want_ids = item.at("ids").get<std::vector<int>>();
    const Encoding got = tok.encode_with_tokens(text);
    EXPECT_EQ(got.tokens, want_tokens)
        << "case " << item.at("id") << " (" << item.at("category") << "): " << text;
    EXPECT_EQ(got.ids, want_ids) << "case " << item.at("id") << " (" << item.at("category") << "): " << text;
    EXPECT_EQ(tok.tokenize(text), want_tokens);
    if (got.tokens != want_tokens || got.ids != want_ids) ++failures;
  }
  EXPECT_EQ(failures, 0);
}

TEST(WordpieceGolden, BertVocabSpecialIds) {
  const FullTokenizer tok(kShared + "/bert/vocab-bert-base-uncased.txt");
  const SpecialIds ids = special_ids(tok.vocab());
  EXPECT_EQ(ids.pad, 0);
  EXPECT_EQ(ids.unk, 100);
  EXPECT_EQ(ids.bos(), 101);
  EXPECT_EQ(ids.eos(), 102);
  EXPECT_EQ(ids.mask, 103);
  EXPECT_EQ(tok.vocab().id("the"), 1996);
  EXPECT_EQ(tok.vocab().token(30521), "##\uff5e");
}

}  // namespace
}  // namespace aben::text
