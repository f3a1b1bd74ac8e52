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
// Integrity without DDS Security (issue #19, docs/reliability.md):
//  - only instructions of announced workers are scored: a decoder whose ComponentStatus
//    (kind decoder, running or idle) was seen with instance_id == Instruction.worker_id. An
//    instruction that comes before its worker's first heartbeat is held for a grace period,
//    then rejected and counted; an unannounced instruction never takes a request's place, so
//    the honest one is still scored.
//  - a run's report is complete only when RUN_END's count agrees with RUN_START's plan and
//    with the queries seen, and every query has its instruction; otherwise it is final but
//    marked incomplete (report.json "complete": false, "missing", "reasons") and aben-metrics
//    exits with kExitIncomplete.
//  - scores and results.jsonl are in query order (seq, then request id), so any number of
//    workers and any failover give the same report to the last digit.
//  - what waits for a partner (queries for instructions, instructions for queries or for a
//    heartbeat) is bounded in count and bytes, per run and in all; oversized scene graphs are
//    dropped and counted; the pending work of a finished run is dropped.
//
// Two layers: MetricsCore (pure: queries, instructions, run markers in; items and reports
// out) and run_metrics() (the DDS loop).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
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
  std::uint32_t expected = 0;  // RUN_END query_count (the largest when RUN_ENDs disagree)
  std::uint32_t planned = 0;   // RUN_START query_count, 0 when unknown
  bool started = false, ended = false;
  std::vector<std::uint32_t> end_counts;  // the distinct counts of the RUN_ENDs seen
  bool final_published = false;
  std::vector<ScoredItem> items;    // scored, in arrival order (items_in_query_order() sorts)
  std::set<std::string> query_ids;  // the distinct queries of this run seen
  std::uint64_t unscored = 0;       // joined but without references (live queries)
  std::uint64_t duplicates = 0;
  std::uint32_t rejected = 0;              // malformed instructions of this run
  std::uint64_t unannounced = 0;           // instructions of workers never announced: not scored
  std::uint64_t late = 0;                  // queries or instructions after the final report
  std::uint64_t scene_graphs_dropped = 0;  // over max_scene_graph_bytes or the pending caps
  std::uint64_t queries_dropped = 0;       // over the pending caps even without scene graph
  std::size_t pending_bytes = 0;           // held by this run's waiting queries and instructions
  std::string model_id;
  std::size_t referential_checked = 0, referential_passed = 0;

  std::uint64_t results() const { return items.size() + unscored; }
  // The final report is due: RUN_END came and as many results as it counts.
  bool all_arrived() const { return ended && results() >= expected; }
  // Queries planned, counted or seen that have no result (the largest of the three counts).
  std::uint64_t missing() const;
  // Why the report does not cover the whole run; empty when it does.
  std::vector<std::string> incomplete_reasons() const;
  bool complete() const { return all_arrived() && incomplete_reasons().empty(); }
};

struct MetricsOptions {
  metrics::ScoreOptions score;       // METEOR 1.5 semantics by default, as aben-eval
  bool referential = true;           // run the referential check where scene graphs exist
  std::size_t max_waiting = 100000;  // instructions held for a query not seen yet
  // Instructions are scored only from announced decoders (see above); held this long for
  // their worker's first heartbeat (--announce-grace), at most max_held of them.
  bool require_announced_workers = true;
  double announce_grace_s = 5.0;
  std::size_t max_held = 10000;
  std::size_t max_announced = 4096;  // decoder ids remembered (forged heartbeats cannot grow it)
  // Real scene graphs are a few KB; a larger one is dropped and counted (--max-scene-graph).
  std::size_t max_scene_graph_bytes = std::size_t{1} << 20;
  // Bytes held by waiting queries and instructions, per run and in all (--max-pending-run,
  // --max-pending): keeps aben-metrics well under 256 MiB whatever its peers send.
  std::size_t max_pending_bytes_per_run = std::size_t{64} << 20;
  std::size_t max_pending_bytes = std::size_t{128} << 20;
};

// What the core rejected or dropped, for the loop's (rate-limited) log.
struct Rejection {
  std::string reason_class;  // "unannounced", "scene-graph", "pending-cap", "late"
  std::string message;
};

class MetricsCore {
 public:
  // kHeld: from a worker not announced yet (released by add_worker_status or rejected by
  // expire_held); kRejected: not scored and not kept (unannounced with the hold full, late,
  // over the pending caps).
  enum class Outcome { kScored, kUnscored, kWaiting, kDuplicate, kHeld, kRejected };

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
  // A heartbeat: a decoder running or idle is announced from now on (its instance id is the
  // worker_id of its instructions). Returns the results of its held instructions that joined.
  std::vector<ScoredItem> add_worker_status(const msg::ComponentStatus& s, std::int64_t now_ns);
  bool announced(const std::string& worker_id) const { return announced_.count(worker_id) > 0; }
  // Rejects (and counts) the held instructions older than the grace period.
  void expire_held(std::int64_t now_ns);
  // What was rejected or dropped since the last call (for the log).
  std::vector<Rejection> take_rejections();

  const RunState* run(const std::string& run_id) const;
  std::vector<std::string> run_ids() const;
  // The run's scored items sorted by the query's seq, then request id: the order of
  // results.jsonl and of the corpus scores, whatever the arrival order.
  std::vector<ScoredItem> items_in_query_order(const std::string& run_id) const;
  // Corpus scores of the run's scored items in query order (CorpusScores{} when none).
  metrics::CorpusScores scores(const std::string& run_id) const;
  // The MetricReport of the run (final_report = all_arrived()).
  msg::MetricReport report(const std::string& run_id, std::int64_t now_ns) const;
  // The final report went out: the run's pending queries and instructions are dropped, and
  // what comes for it later is counted as late.
  void mark_final_published(const std::string& run_id);
  std::size_t waiting() const { return waiting_.size(); }
  std::size_t held() const { return held_.size(); }
  std::size_t pending_queries() const { return queries_.size(); }
  std::size_t pending_bytes() const { return pending_bytes_; }
  std::uint64_t unannounced_rejected() const { return unannounced_rejected_; }

 private:
  struct QueryInfo {
    std::string run_id, sample_id;
    std::uint64_t seq = 0;
    std::vector<std::string> references;
    std::string scene_graph_json;
    Box target;
    std::size_t bytes = 0;  // counted in pending_bytes
  };
  struct PendingInstruction {
    msg::Instruction instruction;  // without its attention (metrics does not need it)
    std::int64_t received_ns = 0;
    std::size_t bytes = 0;
  };
  std::optional<ScoredItem> add_announced(const msg::Instruction& i, std::int64_t now_ns, Outcome* outcome);
  ScoredItem join(const msg::Instruction& i, const QueryInfo& q, std::int64_t now_ns);
  RunState& state(const std::string& run_id);
  RunState* existing(const std::string& run_id);
  bool reserve(const std::string& run_id, std::size_t bytes);
  void release(const std::string& run_id, std::size_t bytes);
  void reject(std::string reason_class, std::string message);

  MetricsOptions options_;
  std::map<std::string, QueryInfo> queries_;             // by request id, until joined
  std::map<std::string, PendingInstruction> waiting_;    // instruction before its query
  std::multimap<std::string, PendingInstruction> held_;  // by worker id: before its heartbeat
  std::set<std::string> announced_;                      // decoders' instance ids
  std::map<std::string, std::string> joined_;            // request id -> run id (dedup)
  std::map<std::string, RunState> runs_;
  std::size_t pending_bytes_ = 0;
  std::uint64_t unannounced_rejected_ = 0;
  std::vector<Rejection> rejections_;
};

// The item id of the object in `scene_graph_json` whose box best overlaps `target`
// (IoU >= 0.5), -1 when none. Throws std::invalid_argument on a JSON that is no scene graph.
int find_target_object(const std::string& scene_graph_json, const Box& target);

// Writes report.json and report.csv of `scores` (write_corpus_report) into `dir`, each under
// its name + `suffix`; report.json also gets the fields of `extra` (completeness, counts).
void write_reports(const std::filesystem::path& dir, const metrics::CorpusScores& scores,
                   const nlohmann::json& extra = nlohmann::json::object(), const std::string& suffix = "");

// The fields report.json adds to the scores of aben-eval: "complete", "missing", "reasons",
// "planned", "expected", "queries_seen", "scored", "unscored", "duplicates", "rejected",
// "unannounced", "late", "scene_graphs_dropped", "queries_dropped".
nlohmann::json completeness_json(const RunState& run);

// aben-metrics' exit status when a final report was incomplete (1 is an error).
inline constexpr int kExitIncomplete = 3;

// <out>/<run_id>/: while the run goes on, results.jsonl.partial gets each result as it comes
// (arrival order); at the final report it is rewritten in query order and, with
// report.json.partial and report.csv.partial, renamed to results.jsonl, report.csv and, last,
// report.json. So a final name always means a final report; an interrupted run leaves only
// .partial files.
class ResultFiles {
 public:
  static constexpr const char* kPartialSuffix = ".partial";

  explicit ResultFiles(std::filesystem::path out_dir);  // empty: writes nothing
  ~ResultFiles();
  std::filesystem::path run_dir(const std::string& run_id) const;
  bool enabled() const { return !out_dir_.empty(); }
  void append(const ScoredItem& item);
  // Rewrites the run's results in query order (seq, then id), every line appended, scored or
  // not, writes the reports, and gives all three files their final names.
  void finish(const std::string& run_id, const metrics::CorpusScores& scores,
              const nlohmann::json& completeness);

 private:
  std::filesystem::path out_dir_;
  std::map<std::string, std::unique_ptr<std::ofstream>> files_;
};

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
  int incomplete_reports = 0;  // final reports marked incomplete
  std::uint64_t scored = 0, duplicates = 0, rejected = 0, unannounced = 0;
  long max_rss_kib = 0;  // the process's peak resident set (getrusage)
  bool interrupted = false;
};

// Checks every path and resource of `config` before any DDS traffic: the WordNet folder
// METEOR reads (when METEOR is on), and that --out can be created and written. Throws
// std::runtime_error with one line naming the option and the path.
void check_startup(const MetricsConfig& config);

// check_startup(), then the DDS loop until `runs` final reports or a stop.
MetricsSummary run_metrics(const MetricsConfig& config);

}  // namespace aben::metrics_component
