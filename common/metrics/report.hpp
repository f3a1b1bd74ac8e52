#pragma once
// Writing scores: the corpus table (text / json / csv) and per-item scores (JSON Lines or
// CSV), with pycocoevalcap's metric names. Used by aben-eval and the training's evaluation.
#include <iosfwd>
#include <string>
#include <string_view>

#include "metrics/corpus.hpp"

namespace aben::metrics {

enum class ReportFormat { kText, kJson, kCsv };

// "text", "json", "csv"; throws std::invalid_argument otherwise.
ReportFormat parse_report_format(std::string_view name);

// The corpus scores. json: one flat object {"Bleu_1": ..., ..., "CIDEr": ...} (plus
// "referential_success" when present); csv: "metric,score" rows; text: an aligned table
// with the item count and METEOR setting.
void write_corpus_report(std::ostream& out, const CorpusScores& scores, ReportFormat format);

// Per-item scores (scores.items must be filled): one JSON object per line, or CSV with a
// header "id,Bleu_1,...,CIDEr" when `csv`.
void write_per_item(std::ostream& out, const CorpusScores& scores, bool csv);

}  // namespace aben::metrics
