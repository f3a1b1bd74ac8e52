#pragma once
// Writing scores: the corpus table (text / json / csv) and per-item scores (JSON Lines or
// CSV), with pycocoevalcap's metric names. Used by aben-eval and the training's evaluation.
#include <iosfwd>
#include <string>
#include <string_view>

#include "aben/metrics/corpus.hpp"

namespace aben::metrics {

// Output names of the referential success (referential_success.hpp) and of its item count.
inline constexpr std::string_view kReferentialName = "Referential_success";
inline constexpr std::string_view kReferentialItemsName = "Referential_items";

enum class ReportFormat { kText, kJson, kCsv };

// "text", "json", "csv"; throws std::invalid_argument otherwise.
ReportFormat parse_report_format(std::string_view name);

// The corpus scores. json: one flat object {"Bleu_1": ..., ..., "CIDEr": ...}; csv:
// "metric,score" rows; text: an aligned table with the item count and METEOR setting.
// When scores.referential_success is set: "Referential_success" (json/csv; "Referential"
// in text) and, when referential_scored > 0, "Referential_items" (the items checked; in
// text "(P of N items with a scene pass; K without a scene not scored)").
void write_corpus_report(std::ostream& out, const CorpusScores& scores, ReportFormat format);

// Per-item scores (scores.items must be filled): one JSON object per line, or CSV with a
// header "id,Bleu_1,...,CIDEr" when `csv`. When any item has a referential value: JSON
// adds "Referential_success" (1 or 0) and "referential_reason" to the scored items; CSV adds
// the columns Referential_success,referential_reason (empty for items without a scene).
void write_per_item(std::ostream& out, const CorpusScores& scores, bool csv);

}  // namespace aben::metrics
