// A vocab.txt (common/text Vocabulary::parse) on arbitrary bytes. parse() accepts any text; what it
// keeps must survive save() and load() unchanged (ids are line numbers), and a tokenizer over it
// must work when it has the special tokens (std::invalid_argument otherwise, as documented).
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "aben/text/tokenizer.hpp"
#include "aben/text/vocab.hpp"
#include "fuzz_support.hpp"

using namespace aben;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const text::Vocabulary vocab = text::Vocabulary::parse(fuzz::as_text(data, size), "fuzz");
  for (int id = 0; id < vocab.size(); ++id) {
    const std::optional<int> found = vocab.find(vocab.token(id));
    fuzz::require(found.has_value() && vocab.token(*found) == vocab.token(id),
                  "a token is not found by its text");
  }

  // Round trip through a file; save() refuses (std::invalid_argument) what a reload would change.
  const auto path = (fuzz::scratch_dir() / "vocab.txt").string();
  bool saved = false;
  try {
    vocab.save(path);
    saved = true;
  } catch (const std::invalid_argument&) {
  }
  if (saved && !vocab.empty()) {
    const text::Vocabulary reloaded = text::Vocabulary::load(path);
    fuzz::require(reloaded.tokens() == vocab.tokens(), "save + load changed the vocabulary");
  }

  try {
    const text::FullTokenizer tokenizer(vocab);
    const auto ids = tokenizer.encode("The red cup, on the shelf's top-left: 3.5 Öl 中文 [CLS]");
    (void)tokenizer.decode(ids);
  } catch (const std::invalid_argument&) {  // no [UNK]
  }
  try {
    (void)text::special_ids(vocab);
  } catch (const std::invalid_argument&) {  // a special token is missing
  }
  return 0;
}
