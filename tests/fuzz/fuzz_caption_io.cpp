// The predictions, references and golden files of aben-eval (common/metrics caption_io) on
// arbitrary bytes, as a JSON file or (first byte odd) a JSON Lines file. Every rejection must be
// a CaptionInputError; what is accepted is joined and scored like aben-eval does.
#include <string>
#include <vector>

#include "aben/metrics/caption_io.hpp"
#include "aben/metrics/corpus.hpp"
#include "fuzz_support.hpp"

using namespace aben;

namespace {

template <typename Read>
auto read_or_empty(Read read) -> decltype(read()) {
  try {
    return read();
  } catch (const metrics::CaptionInputError&) {
    return {};
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string name = (data[0] & 1) ? "items.jsonl" : "items.json";
  const std::string path = fuzz::write_scratch(name, fuzz::as_text(data + 1, size - 1)).string();

  for (const metrics::JsonRecord& r : read_or_empty([&] { return metrics::read_json_records(path); })) {
    fuzz::require(r.value.is_object(), "read_json_records gave a record that is not an object");
    try {
      fuzz::require(!metrics::json_record_id(r).empty(), "json_record_id gave an empty id");
    } catch (const metrics::CaptionInputError&) {
    }
  }
  const auto predictions = read_or_empty([&] { return metrics::read_predictions(path); });
  const auto references = read_or_empty([&] { return metrics::read_references(path); });
  const auto golden = read_or_empty([&] { return metrics::read_golden(path); });
  for (const auto& item : golden) fuzz::require(!item.references.empty(), "a golden item without references");

  std::vector<metrics::CaptionItem> joined;
  try {
    std::vector<std::string> unused;
    joined = metrics::join_predictions(predictions, references, path, &unused);
  } catch (const metrics::CaptionInputError&) {
  }
  if (!golden.empty()) (void)metrics::score_corpus(golden);
  if (!joined.empty()) (void)metrics::score_corpus(joined);
  return 0;
}
