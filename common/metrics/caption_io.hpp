#pragma once
// Reading predictions, references and golden files for aben-eval and the training's
// evaluation. Every file may be
//   - a JSON array of objects,
//   - a JSON object holding such an array under "items" (or "predictions" / "references"),
//   - JSON Lines: one object per line (always so for a *.jsonl file).
// Predictions: {"id": ..., "candidate": "..."} ("text" or "caption" also accepted).
// References:  {"id": ..., "references": ["...", ...]}.
// Golden:      {"id": ..., "candidate": "...", "references": [...]} (cases_public.json).
// Ids may be strings or integers (integers are used in their decimal form).
// Errors throw CaptionInputError with a message naming the file, the line (JSON Lines) or
// item index (and id when known), and the field.
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "aben/metrics/types.hpp"

namespace aben::metrics {

class CaptionInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Prediction {
  std::string id;
  std::string candidate;
  std::string where;  // "file:line 3" / "file: item 3", for messages
};

struct ReferenceSet {
  std::string id;
  std::vector<std::string> references;
  std::string where;
};

// One object of an input file with where it came from ("path:12" for JSON Lines,
// "path: item 4" for an array), for readers of other item files (scene_targets.hpp).
struct JsonRecord {
  nlohmann::json value;  // always an object
  std::string where;
};

// The objects of a file in any of the layouts above. Throws CaptionInputError on an
// unreadable, empty or malformed file, or an element that is not an object.
std::vector<JsonRecord> read_json_records(const std::string& path);
// The record's "id" (a non-empty string, or an integer in decimal); throws CaptionInputError.
std::string json_record_id(const JsonRecord& record);

std::vector<Prediction> read_predictions(const std::string& path);
std::vector<ReferenceSet> read_references(const std::string& path);
std::vector<CaptionItem> read_golden(const std::string& path);

// Pairs every prediction with its references, in prediction order. Throws when a
// prediction's id has no entry in the references (or an empty list); references without a
// prediction are reported in `unused_reference_ids` (when given) and left out.
std::vector<CaptionItem> join_predictions(const std::vector<Prediction>& predictions,
                                          const std::vector<ReferenceSet>& references,
                                          const std::string& references_path,
                                          std::vector<std::string>* unused_reference_ids = nullptr);

}  // namespace aben::metrics
