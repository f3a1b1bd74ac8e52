#pragma once
// The logic of `aben-subword-vectors`: pretrained subword embeddings for the whole of a BERT
// WordPiece vocabulary, from WordNet's glosses and examples (the stand-in for BERT's input
// embeddings; docs/architecture.md, "Deviations from the paper"), written as the (V, E') matrix
// that `aben-train --embedding bert --bert-embeddings` reads.
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace aben::tools {

struct SubwordVectorsConfig {
  std::filesystem::path vocab;                           // BERT vocab.txt
  std::filesystem::path wordnet = "/usr/share/wordnet";  // folder of data.noun ... data.adv
  std::filesystem::path out;                             // .npy, or word2vec text otherwise
  int dim = 0;                                           // 0: the cpu preset's E
  int epochs = 10;
  int window = 5;
  int negatives = 5;
  double subsample = 1e-4;
  float learning_rate = 0.025f;
  std::uint64_t seed = 1;
  bool examples = true;                 // train on the quoted examples too
  bool lemmas = true;                   // prefix each definition with its synset's lemmas
  std::vector<std::string> neighbours;  // tokens whose nearest neighbours are printed
  int neighbour_count = 8;
  bool progress = true;
};

// The dimension used when SubwordVectorsConfig::dim is 0: AbenConfig::preset("cpu").embed.
int default_subword_dim();

// Reads the vocabulary and WordNet, trains, writes `out` and prints a summary line
// ("synsets=... sentences=... tokens=... covered=... dim=... seconds=... out=...") and, for each
// of `neighbours`, "<token>: n1 (cos) n2 (cos) ..." to `report`. Throws on bad input.
void run_subword_vectors(const SubwordVectorsConfig& config, std::ostream& report);

}  // namespace aben::tools
