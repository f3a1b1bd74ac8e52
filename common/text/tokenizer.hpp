#pragma once
// BERT's tokenizer, behaving exactly like google-research/bert tokenization.py:
//   BasicTokenizer     clean text (drop \0, U+FFFD, Cc/Cf controls; whitespace -> ' '), space
//                      out CJK ideographs, split on whitespace, lowercase + NFD accent stripping
//                      (when do_lower_case), split off punctuation.
//   WordpieceTokenizer greedy longest-match-first subwords with "##" continuations; "[UNK]" for
//                      a word that cannot be split or is longer than 100 code points.
//   FullTokenizer      the two in sequence, plus token <-> id conversion.
// Special tokens written in the text ("[CLS]") get no special handling: they are split like
// any text ("[", "cl", "##s", "]"), as in BERT. All three are immutable after construction, so
// one instance may be shared by threads.
#include <string>
#include <string_view>
#include <vector>

#include "aben/text/special_tokens.hpp"
#include "aben/text/vocab.hpp"

namespace aben::text {

class BasicTokenizer {
 public:
  explicit BasicTokenizer(bool do_lower_case = true) : do_lower_case_(do_lower_case) {}
  // UTF-8 text -> words (UTF-8). Invalid UTF-8 bytes are dropped.
  std::vector<std::string> tokenize(std::string_view text) const;
  // The same on code points.
  std::vector<std::u32string> tokenize_u32(std::u32string_view text) const;
  bool do_lower_case() const { return do_lower_case_; }

 private:
  bool do_lower_case_;
};

class WordpieceTokenizer {
 public:
  static constexpr int kDefaultMaxInputCharsPerWord = 100;
  // Keeps a reference: `vocab` must outlive the tokenizer.
  explicit WordpieceTokenizer(const Vocabulary& vocab, std::string unk_token = std::string(kUnkToken),
                              int max_input_chars_per_word = kDefaultMaxInputCharsPerWord);
  // Splits `text` on whitespace, then each word into subwords.
  std::vector<std::string> tokenize(std::string_view text) const;
  // Appends the subwords of one word (no whitespace inside) to `out`; ids to `ids` if non-null.
  void tokenize_word(std::string_view word, std::vector<std::string>& out, std::vector<int>* ids) const;

 private:
  const Vocabulary* vocab_;
  std::string unk_token_;
  int unk_id_;  // -1 if the vocabulary has no unk token
  int max_chars_;
};

struct Encoding {
  std::vector<std::string> tokens;
  std::vector<int> ids;
};

// Where punctuation goes when subwords are joined back into text (see detokenize()).
struct DetokenizeOptions {
  bool skip_special_tokens = true;  // drop [PAD] [CLS] [SEP] [MASK] (keeps [UNK])
  bool rejoin_punctuation = true;   // false: every word separated by one space
};

// Joins WordPiece tokens into text: a "##x" token is glued to the token before it, other
// tokens are separated by one space. With rejoin_punctuation (the default), English
// punctuation is glued back the way it is usually written:
//   - no space before  . , ! ? ; : % ) ] } … and closing quotes ” ’ (when not between words)
//   - no space after   ( [ { ¿ ¡ $ # @ and opening quote “
//   - ' ’ - / & _ between two words are glued on both sides ("robot's", "top-right", "12/25")
//   - . , : between two digit groups are glued on both sides ("3.5", "1,000", "3:45")
// Lowercasing and accent stripping cannot be undone; everything else of a lowercase ASCII
// sentence written in this style round-trips (tokenize -> detokenize gives the text back).
// A "##" token at the start is written without its prefix.
std::string detokenize(const std::vector<std::string>& tokens, const DetokenizeOptions& options = {});

class FullTokenizer {
 public:
  // Loads a vocab.txt. Throws if the file cannot be read or has no "[UNK]".
  explicit FullTokenizer(const std::string& vocab_file, bool do_lower_case = true);
  explicit FullTokenizer(Vocabulary vocab, bool do_lower_case = true);
  // Copies and moves rebind the WordPiece stage to the new object's own vocabulary.
  FullTokenizer(const FullTokenizer& other);
  FullTokenizer(FullTokenizer&& other) noexcept;
  FullTokenizer& operator=(const FullTokenizer&) = delete;
  FullTokenizer& operator=(FullTokenizer&&) = delete;

  std::vector<std::string> tokenize(std::string_view text) const;
  std::vector<int> encode(std::string_view text) const;
  Encoding encode_with_tokens(std::string_view text) const;
  // Throws std::out_of_range naming the first token that is not in the vocabulary.
  std::vector<int> convert_tokens_to_ids(const std::vector<std::string>& tokens) const;
  // Throws std::out_of_range naming the first id outside the vocabulary.
  std::vector<std::string> convert_ids_to_tokens(const std::vector<int>& ids) const;
  // ids -> text through detokenize().
  std::string decode(const std::vector<int>& ids, const DetokenizeOptions& options = {}) const;

  const Vocabulary& vocab() const { return vocab_; }
  const BasicTokenizer& basic() const { return basic_; }
  const WordpieceTokenizer& wordpiece() const { return wordpiece_; }

 private:
  Vocabulary vocab_;
  BasicTokenizer basic_;
  WordpieceTokenizer wordpiece_;
};

// The ids of `tokenizer`'s vocabulary that `texts` use, with the special tokens it has, in
// ascending order. A vocabulary of just these tokens splits every one of the texts into the same
// pieces: WordPiece matches each word greedily, longest piece first, and every piece it matched
// is kept. So a model can carry the few hundred tokens its data uses instead of BERT's 30,522.
std::vector<int> used_token_ids(const FullTokenizer& tokenizer, const std::vector<std::string>& texts);

// Python's str.split(): splits on runs of Unicode whitespace (is_python_space).
std::vector<std::u32string> whitespace_split(std::u32string_view text);

}  // namespace aben::text
