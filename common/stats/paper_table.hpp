#pragma once
// The paper's main table (Table IV of the paper, issue #16) from finished runs: for each row,
// the scores of every seed's test run, their mean and sample std, and Welch's two-sided t-test of
// every metric against ABEN (TF). launch_scripts/paper_table.sh makes the runs; aben-paper-table
// (tools/paper_table) writes docs/paper_table.json and docs/paper_table.md with this.
//
// A run is the folder <results>/<row folder>/seed<k>/ holding predictions.jsonl ({"id", "candidate"}
// per test sample) and scores.json (what aben-train --evaluate --scores writes); a folder without
// scores.json is not finished and is left out.
#include <array>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace aben::stats {

struct PaperRow {
  std::string_view name;    // as in the paper's table
  std::string_view folder;  // under results/paper_table/
};
// The paper's order.
inline constexpr std::array<PaperRow, 5> kPaperRows{{{"VSE", "vse"},
                                                     {"Multi-ABN", "multi-abn"},
                                                     {"ABEN w/o BBSE", "aben-wo-bbse"},
                                                     {"ABEN (SS)", "aben-ss"},
                                                     {"ABEN (TF)", "aben-tf"}}};
// The row every other row is tested against.
inline constexpr std::string_view kReferenceRow = "ABEN (TF)";
// The metrics of a run, in the table's order (coco-caption's names; Referential is the share of
// instructions that pass the simulator's referential check, which no baseline paper reports).
inline constexpr std::array<std::string_view, 8> kTableMetrics{"Bleu_1",  "Bleu_2", "Bleu_3", "Bleu_4",
                                                               "ROUGE_L", "METEOR", "CIDEr",  "Referential"};

// The paper's numbers (x 100, mean and std over its 5 trials) for the 7 metrics it reports.
struct PaperNumbers {
  std::string_view row;
  std::array<double, 7> mean, std;  // kTableMetrics without Referential
};
const std::array<PaperNumbers, 5>& paper_numbers();

struct RunScores {
  int seed = 0;
  std::map<std::string, double> scores;  // kTableMetrics, coco scale (0..1, CIDEr 0..10)
  std::string meteor;                    // the METEOR setting ("1.5")
};
// The kTableMetrics of aben-train's scores JSON (Referential from referential.share); throws
// std::runtime_error naming `where` when a key is missing or the split is not "test".
RunScores run_scores_from_json(const nlohmann::json& scores, const std::string& where);

// The finished runs of one row folder (seed<k>/scores.json), by seed.
std::vector<RunScores> read_row_runs(const std::filesystem::path& row_dir);

// The trivial baseline every row must beat (issue #16): the training split's most frequent
// reference, said for every test sample. Ties go to the sentence that sorts first. Throws
// std::invalid_argument when `sentences` is empty.
std::string most_frequent_sentence(const std::vector<std::string>& sentences);
// Writes {"id", "candidate": sentence} for every id of an aben-eval --references file
// ({"id", "references"} lines), atomically; returns the number of lines. Throws
// std::runtime_error naming file:line on a bad line.
std::size_t write_constant_predictions(const std::filesystem::path& references, const std::string& sentence,
                                       const std::filesystem::path& predictions);
// The kTableMetrics of an aben-eval --format json report (Referential from Referential_success,
// which needs aben-eval --data); throws std::runtime_error naming `where` when one is missing.
std::map<std::string, double> eval_report_scores(const nlohmann::json& report, const std::string& where);

struct PaperTableOptions {
  std::filesystem::path results;                           // holds the row folders
  std::string data;                                        // the data set, as the JSON names it
  std::string predictions_prefix = "results/paper_table";  // of each run's "predictions" path
  // When set: the folder of the trivial baseline, predictions.jsonl (one sentence for every
  // sample) and scores.json (aben-eval's report of it); the table gets a "trivial" entry.
  std::filesystem::path trivial{};
};
// In this key order: {"data", "split": "test", "meteor" (+ "meteor_note"), "t_test", "std", ["trivial":
// {"name", "candidate", "predictions", "scores"},] "rows": [{"name", "runs": [{"seed", "predictions",
// "scores"}], "mean", "std", "p_vs_aben_tf"}]}: every row of kPaperRows in order. "mean" needs one run, "std"
// two; "p_vs_aben_tf" (not for ABEN (TF)) needs two runs of the row and of ABEN (TF). A row without runs has
// "runs": [] and a "note". Throws when runs disagree on the METEOR setting.
nlohmann::ordered_json build_paper_table(const PaperTableOptions& options);

// The table as markdown, x 100 as in the paper: one line per row with our mean +- std and the
// paper's beside it, then the p-values against ABEN (TF).
std::string paper_table_markdown(const nlohmann::ordered_json& table);

// Reads aben-train's predictions JSONL (id, candidate, references, ...) and writes `predictions`
// ({"id", "candidate"} per line) and, when not empty, `references` ({"id", "references"} per line,
// aben-eval's --references format), each atomically. Returns the number of samples.
std::size_t write_compact_predictions(const std::filesystem::path& full,
                                      const std::filesystem::path& predictions,
                                      const std::filesystem::path& references = {});

}  // namespace aben::stats
