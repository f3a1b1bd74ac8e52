// aben-train --embedding bert over the vectors aben-subword-vectors makes: BERT's vocabulary cut
// to the tokens of the training references, a matrix of another width than the model's E
// (projected), kept frozen in the model file.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "aben/model/aben.hpp"
#include "aben/text/embedding_io.hpp"
#include "aben/text/tokenizer.hpp"
#include "aben/train/trainer.hpp"
#include "subword_vectors_tool.hpp"
#include "train_fixture.hpp"

namespace aben::train {

namespace fs = std::filesystem;
namespace {

const std::string kBertVocab = std::string(ABEN_SHARED_DIR) + "/bert/vocab-bert-base-uncased.txt";

TEST(BertEmbedding, TrainerTakesTheSubwordVectorsOfTheTool) {
  const testing::TinyWorld w("bert_embedding", 8);
  const fs::path wordnet = w.root / "wordnet";
  fs::create_directories(wordnet);
  std::ofstream(wordnet / "data.noun")
      << "03147509 06 n 01 cup 0 000 | a small open container; \"a red cup\"\n"
      << "04379964 06 n 01 table 0 000 | furniture with a flat top\n";
  std::ofstream(wordnet / "data.verb")
      << "01835496 38 v 01 bring 0 000 01 + 01 00 | take something to a place\n";
  std::ofstream(wordnet / "data.adj") << "00373046 31 a 01 red 0 000 | of the colour of blood\n";
  std::ofstream(wordnet / "data.adv") << "00001740 02 r 01 left 0 000 | to the left side\n";
  tools::SubwordVectorsConfig sv;
  sv.vocab = kBertVocab;
  sv.wordnet = wordnet;
  sv.out = w.root / "subwords.npy";
  sv.dim = 4;  // the tiny preset's E is 5: the model projects
  sv.epochs = 2;
  sv.progress = false;
  std::ostringstream report;
  tools::run_subword_vectors(sv, report);
  const Eigen::MatrixXf vectors = text::load_npy_matrix(sv.out.string());  // (4, 30522)
  ASSERT_EQ(vectors.rows(), 4);
  ASSERT_EQ(vectors.cols(), 30522);

  TrainOptions o = w.options("run");
  o.epochs = 1;
  o.embedding = "bert";
  o.bert_vocab = kBertVocab;
  o.bert_embeddings = sv.out;
  o.freeze_embedding = true;
  Trainer(w.ds, w.features, o).run();

  const auto best = model::load_model(o.out_dir / "best.ckpt");
  EXPECT_EQ(best.config.embedding, "bert");
  EXPECT_EQ(best.config.embedding_dim, 4);
  EXPECT_TRUE(best.config.freeze_embedding);
  // The model keeps the BERT tokens its training references use, and their vectors.
  const text::FullTokenizer bert(kBertVocab);
  std::vector<std::string> refs;
  for (const auto* s : w.ds.samples(data::Split::kTrain))
    refs.insert(refs.end(), s->references.begin(), s->references.end());
  const std::vector<int> used = text::used_token_ids(bert, refs);
  ASSERT_LT(used.size(), 1000u);
  EXPECT_EQ(best.vocabulary, bert.convert_ids_to_tokens(used));
  Eigen::MatrixXf kept(vectors.rows(), static_cast<Eigen::Index>(used.size()));
  for (std::size_t i = 0; i < used.size(); ++i) kept.col(static_cast<Eigen::Index>(i)) = vectors.col(used[i]);
  // The frozen table in the model file is the tool's matrix, cut to those tokens.
  int tables = 0;
  for (const auto& e : best.store->entries())
    if (e.rows == 4 && e.cols == kept.cols()) {
      ++tables;
      EXPECT_FALSE(e.trainable) << e.name;
      EXPECT_EQ(best.store->find(e.name).value(), kept) << e.name;
    }
  EXPECT_EQ(tables, 1);
}

}  // namespace
}  // namespace aben::train
