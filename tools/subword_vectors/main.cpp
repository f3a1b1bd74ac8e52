// aben-subword-vectors: pretrained subword embeddings for a BERT WordPiece vocabulary, learned
// by skip-gram on WordNet 3.0's glosses and examples; the input of `aben-train --embedding bert`.
#include <CLI/CLI.hpp>
#include <iostream>

#include "aben/util/log.hpp"
#include "subword_vectors_tool.hpp"

int main(int argc, char** argv) {
  aben::tools::SubwordVectorsConfig c;
  CLI::App app{
      "Pretrain subword embeddings for every token of a BERT WordPiece vocabulary, the stand-in for\n"
      "BERT's: WordNet 3.0's glosses and examples (Debian's wordnet-base, ~117,000 synsets, ~2.8 M\n"
      "WordPiece tokens) tokenized with the vocabulary, each sentence in [CLS] ... [SEP], and skip-gram\n"
      "with negative sampling. Writes the (V, E') matrix that aben-train --embedding bert\n"
      "--bert-embeddings reads: .npy, or word2vec text for any other extension. Single-threaded and\n"
      "deterministic for a seed.\n"
      "Time: about 9 s of CPU per epoch at E' = 128, so the default 10 epochs take 1.5 to 4 minutes on\n"
      "a 2-core AMD EPYC (AVX2), depending on what else runs; linear in --epochs and --dim.\n"
      "Example: aben-subword-vectors --vocab vocab.txt --out wordnet_subwords.npy"};
  app.add_option("--vocab", c.vocab, "BERT vocab.txt (one token per line, id = line - 1)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--wordnet", c.wordnet,
                 "WordNet dictionary folder with data.noun, data.verb, data.adj, data.adv")
      ->capture_default_str()
      ->check(CLI::ExistingDirectory);
  app.add_option("--out", c.out, "output: (V, E') float32 .npy, or word2vec text for another extension")
      ->required();
  app.add_option("--dim", c.dim,
                 "E', the vector size (default: the cpu preset's E, " +
                     std::to_string(aben::tools::default_subword_dim()) + ")")
      ->check(CLI::PositiveNumber);
  app.add_option("--epochs", c.epochs, "passes over the text")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--window", c.window, "largest context distance")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--negatives", c.negatives, "negative samples per context word")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--subsample", c.subsample, "word2vec's frequent-token subsampling threshold (0: off)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--lr", c.learning_rate, "start learning rate (decays linearly)")->capture_default_str();
  app.add_option("--seed", c.seed, "seed of initialisation and sampling")->capture_default_str();
  bool no_examples = false, no_lemmas = false, quiet = false;
  app.add_flag("--no-examples", no_examples, "train on the definitions only");
  app.add_flag("--no-lemmas", no_lemmas, "do not prefix each definition with its synset's words");
  app.add_option("--neighbours", c.neighbours, "print the nearest tokens of these tokens after training")
      ->delimiter(',');
  app.add_option("--neighbour-count", c.neighbour_count, "how many neighbours --neighbours prints")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_flag("--quiet", quiet, "no progress on stderr");
  CLI11_PARSE(app, argc, argv);
  c.examples = !no_examples;
  c.lemmas = !no_lemmas;
  c.progress = !quiet;
  try {
    aben::tools::run_subword_vectors(c, std::cout);
    return 0;
  } catch (const std::exception& e) {
    aben::log::error("aben-subword-vectors: ", e.what());
    return 2;
  }
}
