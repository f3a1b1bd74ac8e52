// aben-subword-vectors: the library entry (run_subword_vectors) and the real binary, on a tiny
// WordNet folder and vocabulary the test writes.
#include "subword_vectors_tool.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "aben/model/aben.hpp"
#include "aben/text/embedding_io.hpp"
#include "support/child_process.hpp"
#include "support/scratch_dir.hpp"

namespace aben::tools {
namespace {

const char* kVocab =
    "[PAD]\n[UNK]\n[CLS]\n[SEP]\n[MASK]\na\nthe\ncup\nmug\nfor\ndrinking\nred\ncolor\n##s\n,\n:\n";

// A WordNet folder: one synset per file, the gloss of each with an example.
void write_wordnet(const test::ScratchDir& dir) {
  std::filesystem::create_directories(dir / "wordnet");
  dir.write("wordnet/data.noun",
            "  1 licence header\n"
            "03147509 06 n 02 cup 0 mug 0 000 | a cup for drinking; \"the red cup\"  \n");
  dir.write("wordnet/data.verb", "01835496 38 v 01 drink 0 000 01 + 01 00 | drinking the cup  \n");
  dir.write("wordnet/data.adj", "00373046 31 a 01 red 0 000 | a red color; \"the red cups\"  \n");
  dir.write("wordnet/data.adv", "00001740 02 r 01 redly 0 000 | red  \n");
}

SubwordVectorsConfig tiny_config(const test::ScratchDir& dir, const std::string& out) {
  SubwordVectorsConfig c;
  c.vocab = dir.write("vocab.txt", kVocab);
  c.wordnet = dir / "wordnet";
  c.out = dir / out;
  c.dim = 6;
  c.epochs = 3;
  c.subsample = 0;
  c.progress = false;
  return c;
}

TEST(SubwordVectorsTool, WritesAVectorPerVocabularyTokenAsNpyOrWord2Vec) {
  const test::ScratchDir dir("aben_subword_vectors_tool_test");
  write_wordnet(dir);
  SubwordVectorsConfig c = tiny_config(dir, "v.npy");
  c.neighbours = {"cup"};
  c.neighbour_count = 2;
  std::ostringstream report;
  run_subword_vectors(c, report);
  const text::Vocabulary vocab = text::Vocabulary::load(c.vocab.string());
  const Eigen::MatrixXf npy = text::load_embeddings(c.out.string(), vocab);
  EXPECT_EQ(npy.rows(), 6);
  EXPECT_EQ(npy.cols(), vocab.size());
  EXPECT_NE(report.str().find("synsets=4 sentences=6 "), std::string::npos) << report.str();
  EXPECT_NE(report.str().find(" dim=6 epochs=3 "), std::string::npos) << report.str();
  EXPECT_NE(report.str().find("\ncup: "), std::string::npos) << report.str();

  // The same run as word2vec text gives the same vectors (deterministic for the seed).
  c.out = dir / "v.txt";
  c.neighbours.clear();
  std::ostringstream ignored;
  run_subword_vectors(c, ignored);
  EXPECT_TRUE(text::load_embeddings(c.out.string(), vocab).isApprox(npy, 1e-6f));
}

TEST(SubwordVectorsTool, DefaultDimIsTheCpuPresetsEmbedding) {
  EXPECT_EQ(default_subword_dim(), model::AbenConfig::preset("cpu").embed);
}

TEST(SubwordVectorsTool, ErrorsNameTheFile) {
  const test::ScratchDir dir("aben_subword_vectors_tool_test");
  write_wordnet(dir);
  dir.write("wordnet/data.adj", "00373046 31 a 01 red 0 000 a red color\n");
  SubwordVectorsConfig c = tiny_config(dir, "v.npy");
  std::ostringstream report;
  try {
    run_subword_vectors(c, report);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "wordnet/data.adj").string() + ":1: no '|' before the gloss");
  }
  write_wordnet(dir);
  c.neighbours = {"teapot"};
  EXPECT_THROW(run_subword_vectors(c, report), std::invalid_argument);
}

TEST(SubwordVectorsTool, BinaryEndToEnd) {
  const test::ScratchDir dir("aben_subword_vectors_tool_test");
  write_wordnet(dir);
  const std::string vocab = dir.write("vocab.txt", kVocab).string();
  test::Child ok({std::string(ABEN_BIN_DIR) + "/aben-subword-vectors", "--vocab", vocab, "--wordnet",
                  (dir / "wordnet").string(), "--dim", "4", "--epochs", "2", "--out",
                  (dir / "v.npy").string(), "--neighbours", "cup,red", "--neighbour-count", "3"},
                 (dir / "ok").string());
  ASSERT_EQ(ok.wait_for(std::chrono::seconds(60)), 0) << ok.err();
  EXPECT_NE(ok.out().find("dim=4 epochs=2"), std::string::npos) << ok.out();
  EXPECT_NE(ok.out().find("\nred: "), std::string::npos) << ok.out();
  EXPECT_NE(ok.err().find("skip-gram"), std::string::npos) << ok.err();  // progress on stderr
  EXPECT_EQ(text::load_npy_matrix((dir / "v.npy").string()).cols(), 16);

  test::Child bad({std::string(ABEN_BIN_DIR) + "/aben-subword-vectors", "--vocab", vocab, "--wordnet",
                   dir.path().string(), "--out", (dir / "w.npy").string()},
                  (dir / "bad").string());
  ASSERT_EQ(bad.wait_for(std::chrono::seconds(60)), 2);
  EXPECT_NE(bad.err().find("no WordNet data file data.noun"), std::string::npos) << bad.err();

  test::Child help({std::string(ABEN_BIN_DIR) + "/aben-subword-vectors", "--help"}, (dir / "help").string());
  ASSERT_EQ(help.wait_for(std::chrono::seconds(60)), 0);
  EXPECT_NE(help.out().find("1.5 to 4 minutes"), std::string::npos) << help.out();
}

}  // namespace
}  // namespace aben::tools
