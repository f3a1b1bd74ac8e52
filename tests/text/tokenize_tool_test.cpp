// aben-tokenize: the library entry (run_tokenize) and the real binary.
#include "tokenize_tool.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

namespace aben::tools {
namespace {

using nlohmann::json;
const std::string kVocab = std::string(ABEN_SHARED_DIR) + "/bert/vocab-bert-base-uncased.txt";

TokenizeConfig config_for(const std::string& vocab, bool detokenize = false) {
  TokenizeConfig c;
  c.vocab_path = vocab;
  c.detokenize = detokenize;
  return c;
}

std::vector<json> run_lines(const TokenizeConfig& config, const std::string& input, int* failures = nullptr) {
  std::istringstream in(input);
  std::ostringstream out;
  const int f = run_tokenize(config, in, out);
  if (failures) *failures = f;
  std::vector<json> lines;
  std::istringstream got(out.str());
  for (std::string l; std::getline(got, l);) lines.push_back(json::parse(l));
  return lines;
}

TEST(TokenizeTool, OneObjectPerStdinLine) {
  const auto lines = run_lines(config_for(kVocab), "Move the sprayer.\r\n\ngrayis cup\n");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0]["text"], "Move the sprayer.");
  EXPECT_EQ(lines[0]["tokens"], (json{"move", "the", "spray", "##er", "."}));
  EXPECT_EQ(lines[0]["ids"], (json{2693, 1996, 12509, 2121, 1012}));
  EXPECT_EQ(lines[1]["tokens"], json::array());
  EXPECT_EQ(lines[2]["tokens"], (json{"gray", "##is", "cup"}));
}

TEST(TokenizeTool, DetokenizeAcceptsIdsTokensAndTokenizeOutput) {
  const TokenizeConfig config = config_for(kVocab, true);
  const auto lines = run_lines(config,
                               "2693 1996 12509 2121 1012\n"
                               "[2693, 1996, 12509, 2121, 1012]\n"
                               "[\"gray\", \"##is\", \"cup\"]\n"
                               "{\"tokens\": [\"top\", \"-\", \"right\"]}\n"
                               "[CLS] move the spray ##er [SEP]\n");
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0]["text"], "move the sprayer.");
  EXPECT_EQ(lines[1]["text"], "move the sprayer.");
  EXPECT_EQ(lines[2]["text"], "grayis cup");
  EXPECT_EQ(lines[2]["ids"], (json{3897, 2483, 2452}));
  EXPECT_EQ(lines[3]["text"], "top-right");
  EXPECT_EQ(lines[4]["text"], "move the sprayer");
}

TEST(TokenizeTool, BadLinesReportAnErrorAndTheRunGoesOn) {
  int failures = 0;
  const auto lines = run_lines(config_for(kVocab, true), "5 99999999\nzebraqq\nthe\n", &failures);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(failures, 2);
  EXPECT_EQ(lines[0]["line"], 1);
  EXPECT_NE(lines[0]["error"].get<std::string>().find("99999999"), std::string::npos);
  EXPECT_NE(lines[1]["error"].get<std::string>().find("zebraqq"), std::string::npos);
  EXPECT_EQ(lines[2]["text"], "the");
}

TEST(TokenizeTool, MissingVocabularyThrowsWithThePath) {
  std::istringstream in;
  std::ostringstream out;
  try {
    run_tokenize(config_for("/nonexistent/v.txt"), in, out);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/v.txt"), std::string::npos);
  }
}

std::string run_command(const std::string& cmd, int& status) {
  std::FILE* p = popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error("popen failed: " + cmd);
  std::string out;
  std::array<char, 4096> buf{};
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), p)) > 0;) out.append(buf.data(), n);
  status = pclose(p);
  return out;
}

TEST(TokenizeTool, BinaryPipesIntoItsOwnDetokenize) {
  const std::string bin = std::string(ABEN_BIN_DIR) + "/aben-tokenize";
  int status = -1;
  const std::string out = run_command(bin + " --vocab " + kVocab + " --text 'Bring me the cup, please!' | " +
                                          bin + " --vocab " + kVocab + " --detokenize",
                                      status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_EQ(json::parse(out)["text"], "bring me the cup, please!");
  run_command(bin + " --vocab /nonexistent/v.txt --text x 2>/dev/null", status);
  EXPECT_NE(status, 0);
}

}  // namespace
}  // namespace aben::tools

namespace aben::tools {
namespace {

TEST(TokenizeTool, TrainVocabWritesAVocabularyTheTokenizerLoads) {
  const std::string path = testing::TempDir() + "aben_tokenize_tool_trained.txt";
  TokenizeConfig config;
  config.vocab_path = path;
  config.train_vocab_size = 60;
  std::istringstream in("Bring me the gray cup.\nPut the bluish glass on the shelf.\nthe pinkish doll\n");
  std::ostringstream out;
  run_train_vocab(config, in, out);
  const nlohmann::json summary = nlohmann::json::parse(out.str());
  EXPECT_EQ(summary["sentences"], 3);
  const text::FullTokenizer tok(path);
  EXPECT_EQ(summary["size"], tok.vocab().size());
  EXPECT_LE(tok.vocab().size(), 60);
  EXPECT_EQ(tok.vocab().token(0), "[PAD]");
  const auto ids = tok.encode("bring the grayis cup");
  EXPECT_EQ(std::count(ids.begin(), ids.end(), tok.vocab().id("[UNK]")), 0);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace aben::tools
