#pragma once
// Subword embeddings pretrained on English text, the stand-in for BERT's input embeddings when
// BERT's weights are not at hand: sentences tokenized with a BERT WordPiece vocabulary, each
// wrapped in [CLS] ... [SEP], and skip-gram with negative sampling (skipgram.hpp) over the ids.
// The result has a vector for every vocabulary id, in the layout aben-train's
// `--embedding bert --bert-embeddings` reads (embedding_io.hpp). Deterministic for a seed.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "aben/text/skipgram.hpp"
#include "aben/text/tokenizer.hpp"

namespace aben::text {

struct SubwordVectors {
  Eigen::MatrixXf vectors;     // (dim, vocab size), column i = token id i
  std::int64_t tokens = 0;     // WordPiece tokens trained on, [CLS] and [SEP] included
  std::int64_t sentences = 0;  // non-empty sentences
  std::vector<bool> occurs;    // (vocab size) the id occurs in the text
  int covered = 0;             // ids that occur (the others keep their small random start)
};

// Encodes `sentences` with `tokenizer` (empty ones are dropped), wraps each in [CLS] ... [SEP]
// and trains skip-gram. options.show_progress also shows the tokenization on stderr.
SubwordVectors train_subword_vectors(const FullTokenizer& tokenizer,
                                     const std::vector<std::string>& sentences,
                                     const SkipGramOptions& options = {});

// The `k` ids nearest to `id` by cosine similarity (itself excluded), nearest first; ties
// broken by the smaller id. Ids in `skip` (e.g. tokens never trained) are never returned.
std::vector<std::pair<int, float>> nearest_neighbours(const Eigen::MatrixXf& embeddings, int id, int k,
                                                      const std::vector<bool>& skip = {});

}  // namespace aben::text
