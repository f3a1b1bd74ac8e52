// The WordPiece tokenizer on arbitrary text (common/text): BERT's uncased vocabulary from
// shared/ when it is there, else a small built-in one. Invalid UTF-8 is dropped by contract, so
// no input may throw; the ids it gives must map back to tokens, and decode() must take them.
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "aben/text/tokenizer.hpp"
#include "aben/text/word_vocab.hpp"
#include "fuzz_support.hpp"

namespace {

using namespace aben;

text::Vocabulary load_vocab() {
  const std::filesystem::path bert =
      std::filesystem::path(ABEN_SHARED_DIR) / "bert/vocab-bert-base-uncased.txt";
  if (std::filesystem::exists(bert)) return text::Vocabulary::load(bert.string());
  return text::Vocabulary({"[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]", "the", "red", "cup",
                           "on",    "##s",   "##e",   "a",     "b",      "c",   "##a", "##b",
                           "##c",   ".",     ",",     "'",     "-",      "é",   "中"});
}

const text::FullTokenizer& wordpiece(bool lower) {
  static const text::FullTokenizer lowered(load_vocab(), true);
  static const text::FullTokenizer cased(load_vocab(), false);
  return lower ? lowered : cased;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool lower = (data[0] & 1) != 0;
  const std::string_view input = fuzz::as_text(data + 1, size - 1);
  const text::FullTokenizer& tokenizer = wordpiece(lower);

  const text::Encoding enc = tokenizer.encode_with_tokens(input);
  fuzz::require(enc.tokens.size() == enc.ids.size(), "encode_with_tokens: tokens and ids differ in number");
  fuzz::require(tokenizer.convert_ids_to_tokens(enc.ids) == enc.tokens, "ids do not map back to the tokens");
  fuzz::require(tokenizer.convert_tokens_to_ids(enc.tokens) == enc.ids, "tokens do not map back to the ids");
  fuzz::require(tokenizer.encode(input) == enc.ids, "encode and encode_with_tokens disagree");
  const std::string decoded = tokenizer.decode(enc.ids);
  (void)text::detokenize(enc.tokens, {.skip_special_tokens = false, .rejoin_punctuation = false});

  // Decoding then encoding again must not throw either (the decoder's text goes to the metrics).
  (void)tokenizer.encode(decoded);
  (void)text::python_strip(input);

  // Word-level tokens over the same text (the ablation's tokenizer).
  static const text::WordTokenizer words(text::build_word_vocab({"the red cup", "on a shelf"}), true);
  const std::vector<int> word_ids = words.encode(input);
  (void)words.decode(word_ids);
  return 0;
}
