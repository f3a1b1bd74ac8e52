#pragma once
// aben-metrics: joins every Instruction with the references (and scene graph) of its
// FetchQuery by request id, keeps running and final corpus metrics per run (BLEU-1..4,
// ROUGE-L, METEOR, CIDEr with common/metrics, the referential success with common/sim where
// scene graphs exist), writes every result to results.jsonl and the report to report.json /
// report.csv (the formats of aben-eval), publishes MetricReport and prints the table when a
// run is complete (RUN_END's query_count results scored).
//
// Exactly once: the first instruction of a request id is scored; later ones (a worker redoing
// a request around a failure) are counted as duplicates and dropped.
//
// Two layers: MetricsCore (pure: queries, instructions, run markers in; items and reports
// out) and run_metrics() (the DDS loop).
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "aben/metrics/corpus.hpp"
#include "aben/msg/messages.hpp"
#include "component/options.hpp"

namespace aben::metrics_component {

// One joined result (a line of results.jsonl).
struct ScoredItem {
  std::string request_id, run_id, sample_id;
  std::uint64_t seq = 0;
  std::string candidate;
  std::vector<std::string> references;
  std::vector<std::string> tokens;
  std::string model_id, worker_id;
  double encode_ms = 0, decode_ms = 0;
  double latency_ms = 0;            // capture -> joined here (CLOCK_REALTIME)
  std::optional<bool> referential;  // the referential check, when the query had a scene graph
  std::string referential_reason;

  // {"id": request_id, "candidate", "references", ...}: aben-eval reads this file as both
  // --predictions and --references.
  nlohmann::json to_json() const;
};

struct RunState {
  std::string run_id;
  std::uint32_t expected = 0;  // RUN_END query_count
  bool ended = false;
  bool final_published = false;
  std::vector<ScoredItem> items;  // scored, in arrival order (the order of results.jsonl)
  std::uint64_t unscored = 0;     // joined but without references (live queries)
  std::uint64_t duplicates = 0;
  std::uint32_t rejected = 0;  // malformed instructions of this run
  std::string model_id;
  std::size_t referential_checked = 0, referential_passed = 0;
  bool complete() const { return ended && items.size() + unscored >= expected; }
};

struct MetricsOptions {
  metrics::ScoreOptions score;       // METEOR 1.5 semantics by default, as aben-eval
  bool referential = true;           // run the referential check where scene graphs exist
  std::size_t max_waiting = 100000;  // instructions held for a query not seen yet
};

class MetricsCore {
 public:
  enum class Outcome { kScored, kUnscored, kWaiting, kDuplicate };

  explicit MetricsCore(MetricsOptions options = {});

  // Remembers the references, scene graph and target box of a query (not its image).
  // Returns the results of instructions that were waiting for it.
  std::vector<ScoredItem> add_query(const msg::FetchQuery& q);
  // Joins an instruction with its query. `now_ns` gives the latency. Returns the result when
  // joined now (outcome kScored / kUnscored), nothing when it waits for its query or is a
  // duplicate.
  std::optional<ScoredItem> add_instruction(const msg::Instruction& i, std::int64_t now_ns,
                                            Outcome* outcome = nullptr);
  void add_run_control(const msg::RunControl& rc);
  void count_rejected(const std::string& run_id);

  const RunState* run(const std::string& run_id) const;
  std::vector<std::string> run_ids() const;
  // Corpus scores of the run's scored items, in arrival order (CorpusScores{} when none).
  metrics::CorpusScores scores(const std::string& run_id) const;
  // The MetricReport of the run (final_report = complete()).
  msg::MetricReport report(const std::string& run_id, std::int64_t now_ns) const;
  void mark_final_published(const std::string& run_id);
  std::size_t waiting() const { return waiting_.size(); }

 private:
  struct QueryInfo {
    std::string run_id, sample_id;
    std::vector<std::string> references;
    std::string scene_graph_json;
    Box target;
  };
  ScoredItem join(const msg::Instruction& i, const QueryInfo& q, std::int64_t now_ns);
  RunState& state(const std::string& run_id);

  MetricsOptions options_;
  std::map<std::string, QueryInfo> queries_;                                  // by request id, until joined
  std::map<std::string, std::pair<msg::Instruction, std::int64_t>> waiting_;  // instruction before its query
  std::map<std::string, std::string> joined_;                                 // request id -> run id (dedup)
  std::map<std::string, RunState> runs_;
};

// The item id of the object in `scene_graph_json` whose box best overlaps `target`
// (IoU >= 0.5), -1 when none. Throws std::invalid_argument on a JSON that is no scene graph.
int find_target_object(const std::string& scene_graph_json, const Box& target);

// Writes report.json and report.csv of `scores` (write_corpus_report) into `dir`.
void write_reports(const std::filesystem::path& dir, const metrics::CorpusScores& scores);

struct MetricsConfig {
  component::CommonOptions common;
  MetricsOptions options;
  std::filesystem::path out_dir;   // <out>/<run_id>/results.jsonl, report.json, report.csv; empty = none
  int runs = 0;                    // exit after this many final reports (0: until stopped)
  double report_period_s = 5.0;    // running reports
  double final_timeout_s = 120.0;  // after RUN_END, publish a final report when nothing came for this long
  bool print_table = true;
  int examples = 0;  // example instructions printed beside their references
  bool handle_signals = true;
};

struct MetricsSummary {
  int final_reports = 0;
  std::uint64_t scored = 0, duplicates = 0, rejected = 0;
  bool interrupted = false;
};

MetricsSummary run_metrics(const MetricsConfig& config);

}  // namespace aben::metrics_component
