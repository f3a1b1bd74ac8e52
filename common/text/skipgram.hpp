#pragma once
// Skip-gram word embeddings with negative sampling (Mikolov et al. 2013, word2vec's SGNS), for the
// ablation "ABEN w/o BBSE". Single-threaded and fully deterministic for a seed: the random
// numbers come from aben's own generator (no std:: distribution), so results do not depend on
// the standard library.
//
// Per centre word and each context word within a random window b in [1, window]: the context's
// input vector is trained to predict the centre word against `negatives` words drawn from the
// unigram distribution raised to 3/4; the learning rate decays linearly to 1e-4 of its start
// over all epochs; frequent words are subsampled (word2vec's formula, threshold `subsample`).
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "aben/text/word_vocab.hpp"

namespace aben::text {

struct SkipGramOptions {
  int dim = 100;
  int window = 5;
  int negatives = 5;
  int epochs = 5;
  std::uint64_t seed = 1;
  float learning_rate = 0.025f;
  double subsample = 1e-3;  // 0 turns subsampling off
  bool show_progress = false;
};

// `sentences` are token ids in [0, vocab_size). Returns the input vectors, (dim, vocab_size), one
// column per token id (the embedding layout of embedding_io.hpp); ids that never occur keep their
// small random initial vector. Throws std::invalid_argument on a bad option or an id out of range.
Eigen::MatrixXf train_skipgram(const std::vector<std::vector<int>>& sentences, int vocab_size,
                               const SkipGramOptions& options = {});
Eigen::MatrixXf train_skipgram(const std::vector<std::vector<int>>& sentences, int vocab_size, int dim,
                               int window, int negatives, int epochs, std::uint64_t seed);

// Encodes `sentences` with `tokenizer`, wraps each in [CLS] ... [SEP] (so the decoder's begin and
// end tokens get vectors too) and trains. Returns (dim, tokenizer.vocab().size()).
Eigen::MatrixXf train_skipgram(const WordTokenizer& tokenizer, const std::vector<std::string>& sentences,
                               const SkipGramOptions& options = {});

// Cosine similarity of two columns of an embedding matrix (0 if either is zero).
float embedding_cosine(const Eigen::MatrixXf& embeddings, int a, int b);

}  // namespace aben::text
