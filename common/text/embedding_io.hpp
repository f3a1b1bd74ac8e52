#pragma once
// Embedding matrices that go with a vocabulary: row i of the file is the vector of token id i.
//
// In memory aben stores embeddings as Eigen::MatrixXf of shape (dim, vocab_size): ONE COLUMN PER
// TOKEN, so embeddings.col(id) is the vector of token `id` (the one-column-per-sample convention
// of aben's nn code). A C-order (vocab_size, dim) .npy has exactly this memory layout.
//
// Formats:
//   NumPy .npy  version 1.0/2.0/3.0, 2-D, C order, dtype float32 or float64 (little or big endian;
//               float64 is narrowed to float). Fortran order, other dtypes, other ranks, truncated
//               or over-long data and non-finite values are rejected with a message naming the file.
//   word2vec text  a "<count> <dim>" header line, then "<word> <v1> ... <vdim>" per line
//               (what gensim's save_word2vec_format(binary=False) writes). Rows are matched to the
//               vocabulary by word.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "aben/text/vocab.hpp"

namespace aben::text {

// Reads a 2-D .npy; returns (cols, rows) of the stored (rows, cols) array, i.e. one column per row.
Eigen::MatrixXf load_npy_matrix(const std::string& path);
// Writes `embeddings` (dim, n) as a C-order float32 (n, dim) .npy (version 1.0).
void save_npy_matrix(const std::string& path, const Eigen::MatrixXf& embeddings);

struct Word2VecText {
  std::vector<std::string> words;  // (count)
  Eigen::MatrixXf vectors;         // (dim, count), column i is the vector of words[i]
};
// Throws std::runtime_error naming the file and line on a bad header, a line with the wrong
// number of values, a value that is not a finite number, a duplicated word, or missing lines.
Word2VecText load_word2vec_text(const std::string& path);
void save_word2vec_text(const std::string& path, const std::vector<std::string>& words,
                        const Eigen::MatrixXf& vectors);

// What to do with a vocabulary token that has no vector in a word2vec file.
enum class MissingTokenPolicy {
  kError,   // throw, naming how many and the first few (default)
  kZero,    // a zero vector
  kRandom,  // uniform in [-0.5/dim, 0.5/dim] (word2vec's initialisation), from `seed`
};

struct EmbeddingLoadOptions {
  MissingTokenPolicy missing = MissingTokenPolicy::kError;
  std::uint64_t seed = 1;
};

// (dim, vocab.size()): the word2vec vectors placed at their tokens' ids. Words that are not in
// the vocabulary are ignored.
Eigen::MatrixXf align_to_vocab(const Word2VecText& w2v, const Vocabulary& vocab,
                               const EmbeddingLoadOptions& options = {});

// Loads the embeddings of `vocab` from a .npy (by extension; the row count must equal
// vocab.size()) or a word2vec text file (anything else). Returns (dim, vocab.size()).
Eigen::MatrixXf load_embeddings(const std::string& path, const Vocabulary& vocab,
                                const EmbeddingLoadOptions& options = {});

}  // namespace aben::text
