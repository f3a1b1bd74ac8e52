#pragma once
// Learns a WordPiece vocabulary from training sentences (aben's default, since BERT's files
// cannot be downloaded at run time).
//
// The vocabulary is, in this order:
//   1. the special tokens [PAD]=0 [UNK]=1 [CLS]=2 [SEP]=3 [MASK]=4 (special_tokens.hpp);
//   2. every character of the (BasicTokenizer-normalised) training words, sorted by code point,
//      then the "##" form of each, in the same order, so any word made of seen characters
//      splits into known subwords and is never [UNK];
//   3. merged tokens, in the order they were chosen, until `vocab_size` tokens.
// Each step merges the adjacent pair (a, b) with the highest WordPiece likelihood score
// count(ab) / (count(a) * count(b)) over the word counts, compared exactly in integers. Ties go
// to the lexicographically smallest (a, b) (byte order of the UTF-8 strings), so training is
// deterministic and independent of the order of the sentences. A merge of "x" and "##y" is "xy";
// of "##x" and "##y" is "##xy". When a merge produces a token already in the vocabulary, the
// words are merged but no token is added.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "aben/text/vocab.hpp"

namespace aben::text {

struct WordpieceTrainerOptions {
  int vocab_size = 2000;            // target size, special tokens and alphabet included
  std::int64_t min_word_count = 1;  // words seen fewer times are ignored
  bool do_lower_case = true;        // the BasicTokenizer setting the vocabulary will be used with
  int max_word_chars = 100;         // longer words are ignored (the tokenizer makes them [UNK] anyway)
  bool show_progress = false;       // a progress bar on stderr over the merges
};

// Word -> count, after BasicTokenizer(do_lower_case).
std::map<std::string, std::int64_t> count_words(const std::vector<std::string>& sentences,
                                                bool do_lower_case = true);

// Throws std::invalid_argument when vocab_size < 1 or min_word_count < 1. When the special tokens
// and the alphabet alone exceed vocab_size, they are all kept (a warning is logged).
Vocabulary train_wordpiece(const std::vector<std::string>& sentences,
                           const WordpieceTrainerOptions& options = {});
Vocabulary train_wordpiece_from_counts(const std::map<std::string, std::int64_t>& word_counts,
                                       const WordpieceTrainerOptions& options = {});

}  // namespace aben::text
