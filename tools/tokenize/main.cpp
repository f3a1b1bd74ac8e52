// aben-tokenize: BERT WordPiece tokenization (or its reverse) of text, one JSON object per line;
// --train-vocab N learns a WordPiece vocabulary from sentences instead.
#include <CLI/CLI.hpp>
#include <iostream>

#include "aben/util/log.hpp"
#include "tokenize_tool.hpp"

int main(int argc, char** argv) {
  aben::tools::TokenizeConfig config;
  CLI::App app{
      "Tokenize text into BERT WordPiece tokens and ids (one JSON object per input line), "
      "or turn ids/tokens back into text with --detokenize."};
  app.add_option("--vocab", config.vocab_path,
                 "vocab.txt (one token per line, id = line - 1); with --train-vocab, the file to write")
      ->required();
  app.add_option("--text", config.text, "text to process instead of the lines of stdin");
  app.add_flag("--detokenize", config.detokenize,
               "input lines are ids or tokens (whitespace-separated, a JSON array, or tokenize output)");
  app.add_option(
         "--train-vocab", config.train_vocab_size,
         "learn a WordPiece vocabulary of this many tokens from the input sentences and write it to --vocab")
      ->check(CLI::PositiveNumber);
  app.add_option("--min-count", config.min_word_count, "--train-vocab: ignore words seen fewer times")
      ->check(CLI::PositiveNumber);
  bool cased = false, no_rejoin = false;
  app.add_flag("--cased", cased, "do not lowercase or strip accents (for a cased vocabulary)");
  app.add_flag("--no-rejoin", no_rejoin, "--detokenize: put a space between all words, punctuation too");
  app.add_flag("--keep-special", config.keep_special_tokens, "--detokenize: keep [CLS] [SEP] [PAD] [MASK]");
  CLI11_PARSE(app, argc, argv);
  config.lower_case = !cased;
  config.rejoin_punctuation = !no_rejoin;
  try {
    if (config.train_vocab_size > 0) {
      aben::tools::run_train_vocab(config, std::cin, std::cout);
      return 0;
    }
    const int failures = aben::tools::run_tokenize(config, std::cin, std::cout);
    if (failures > 0) {
      aben::log::error("aben-tokenize: ", failures, " input line(s) failed (see the \"error\" objects)");
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    aben::log::error("aben-tokenize: ", e.what());
    return 2;
  }
}
