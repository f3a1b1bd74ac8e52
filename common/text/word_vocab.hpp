#pragma once
// Word-level tokens for the paper's ablation "ABEN w/o BBSE" (word tokens with skip-gram
// embeddings instead of BERT subwords). Words are what BasicTokenizer gives (lowercased, accents
// stripped, punctuation split off), so the word and WordPiece paths see the same text.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "aben/text/tokenizer.hpp"
#include "aben/text/vocab.hpp"

namespace aben::text {

struct WordVocabOptions {
  std::int64_t min_count = 1;  // rarer words are left out and become [UNK]
  int max_size = 0;            // 0: no limit; else at most this many tokens, special tokens included
  bool do_lower_case = true;
};

// The special tokens first ([PAD]=0 [UNK]=1 [CLS]=2 [SEP]=3 [MASK]=4), then the words by
// descending count, equal counts in byte order of their UTF-8. Saved and loaded like any vocab.txt.
// Throws std::invalid_argument on min_count < 1, a negative max_size, or a max_size smaller than
// the special tokens.
Vocabulary build_word_vocab(const std::vector<std::string>& sentences, const WordVocabOptions& options = {});

class WordTokenizer {
 public:
  // Throws std::invalid_argument if `vocab` lacks one of the special tokens.
  explicit WordTokenizer(Vocabulary vocab, bool do_lower_case = true);

  std::vector<std::string> tokenize(std::string_view text) const;  // words, unknown ones as [UNK]
  std::vector<int> encode(std::string_view text) const;
  // ids -> text through detokenize() (no "##" tokens in a word vocabulary).
  std::string decode(const std::vector<int>& ids, const DetokenizeOptions& options = {}) const;

  const Vocabulary& vocab() const { return vocab_; }
  const SpecialIds& special() const { return special_; }

 private:
  Vocabulary vocab_;
  BasicTokenizer basic_;
  SpecialIds special_;
};

}  // namespace aben::text
