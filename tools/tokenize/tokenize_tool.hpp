#pragma once
// The logic of `aben-tokenize`: one JSON object per input line.
//   tokenize:   {"text": "...", "tokens": [...], "ids": [...]}
//   detokenize: {"text": "...", "tokens": [...], "ids": [...]} from a line that is a JSON array of
//               ids or tokens, a JSON object with "ids" or "tokens" (the tokenize output), or
//               whitespace-separated ids or tokens.
// A line that fails gives {"line": n, "error": "..."} and the run goes on; run() returns the
// number of failed lines. With train_vocab_size > 0 the command learns a vocabulary instead.
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>

#include "aben/text/tokenizer.hpp"

namespace aben::tools {

struct TokenizeConfig {
  std::string vocab_path;
  std::optional<std::string> text;  // a single input instead of stdin lines
  bool detokenize = false;
  bool lower_case = true;
  bool rejoin_punctuation = true;
  bool keep_special_tokens = false;
  int train_vocab_size = 0;         // > 0: learn a WordPiece vocabulary of this size instead
  std::int64_t min_word_count = 1;  // for training
};

// One input line -> one compact JSON line (no newline). Throws on a malformed line.
std::string tokenize_line(const text::FullTokenizer& tok, const std::string& line);
std::string detokenize_line(const text::FullTokenizer& tok, const std::string& line,
                            const text::DetokenizeOptions& options);

// Reads the vocabulary (throws if it cannot), then processes config.text or every line of `in`.
int run_tokenize(const TokenizeConfig& config, std::istream& in, std::ostream& out);

// Learns a WordPiece vocabulary of config.train_vocab_size tokens from the sentences of `in` (one
// per line, or config.text), writes it to config.vocab_path, and prints one JSON summary line.
void run_train_vocab(const TokenizeConfig& config, std::istream& in, std::ostream& out);

}  // namespace aben::tools
