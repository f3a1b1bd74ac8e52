// aben-tokenize: BERT WordPiece tokenization (or its reverse) of text, one JSON object per line.
#include <CLI/CLI.hpp>
#include <iostream>

#include "tokenize_tool.hpp"
#include "util/log.hpp"

int main(int argc, char** argv) {
  aben::tools::TokenizeConfig config;
  CLI::App app{"Tokenize text into BERT WordPiece tokens and ids (one JSON object per input line), "
               "or turn ids/tokens back into text with --detokenize."};
  app.add_option("--vocab", config.vocab_path, "vocab.txt (one token per line, id = line - 1)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--text", config.text, "text to process instead of the lines of stdin");
  app.add_flag("--detokenize", config.detokenize,
               "input lines are ids or tokens (whitespace-separated, a JSON array, or tokenize output)");
  bool cased = false, no_rejoin = false;
  app.add_flag("--cased", cased, "do not lowercase or strip accents (for a cased vocabulary)");
  app.add_flag("--no-rejoin", no_rejoin, "--detokenize: put a space between all words, punctuation too");
  app.add_flag("--keep-special", config.keep_special_tokens, "--detokenize: keep [CLS] [SEP] [PAD] [MASK]");
  CLI11_PARSE(app, argc, argv);
  config.lower_case = !cased;
  config.rejoin_punctuation = !no_rejoin;
  try {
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
