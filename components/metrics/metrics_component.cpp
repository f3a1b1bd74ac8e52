#include "metrics/metrics_component.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>

#include "aben/metrics/report.hpp"
#include "aben/sim/referential.hpp"
#include "aben/sim/scene_graph.hpp"
#include "aben/util/log.hpp"
#include "component/node.hpp"

namespace aben::metrics_component {
namespace {

using json = nlohmann::json;

float iou(const Box& a, const Box& b) {
  const float x0 = std::max(a.x, b.x), y0 = std::max(a.y, b.y);
  const float x1 = std::min(a.right(), b.right()), y1 = std::min(a.bottom(), b.bottom());
  const float inter = std::max(0.f, x1 - x0) * std::max(0.f, y1 - y0);
  const float uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.f;
}

std::string safe_name(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  return out.empty() ? "run" : out;
}

}  // namespace

json ScoredItem::to_json() const {
  json j{{"id", request_id},       {"run_id", run_id},       {"seq", seq},
         {"sample_id", sample_id}, {"candidate", candidate}, {"references", references},
         {"tokens", tokens},       {"model_id", model_id},   {"worker_id", worker_id},
         {"encode_ms", encode_ms}, {"decode_ms", decode_ms}, {"latency_ms", latency_ms}};
  j["referential"] = referential ? json(*referential) : json(nullptr);
  if (!referential_reason.empty()) j["referential_reason"] = referential_reason;
  return j;
}

int find_target_object(const std::string& scene_graph_json, const Box& target) {
  sim::SceneGraph g;
  try {
    g = json::parse(scene_graph_json).get<sim::SceneGraph>();
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("FetchQuery.scene_graph_json: not a scene graph: ") + e.what());
  }
  int best = -1;
  float best_iou = 0.5f;
  for (const auto& o : g.objects) {
    const float v = iou(o.box, target);
    if (v >= best_iou) {
      best_iou = v;
      best = o.id;
    }
  }
  return best;
}

MetricsCore::MetricsCore(MetricsOptions options) : options_(std::move(options)) {}

RunState& MetricsCore::state(const std::string& run_id) {
  auto it = runs_.find(run_id);
  if (it == runs_.end()) {
    it = runs_.emplace(run_id, RunState{}).first;
    it->second.run_id = run_id;
  }
  return it->second;
}

std::vector<ScoredItem> MetricsCore::add_query(const msg::FetchQuery& q) {
  std::vector<ScoredItem> out;
  if (joined_.count(q.request_id)) return out;  // a re-sent query of a scored request
  QueryInfo info{q.run_id, q.sample_id, q.references, q.scene_graph_json, q.target};
  auto w = waiting_.find(q.request_id);
  if (w != waiting_.end()) {
    ScoredItem item = join(w->second.first, info, w->second.second);
    waiting_.erase(w);
    out.push_back(std::move(item));
    return out;
  }
  queries_.insert_or_assign(q.request_id, std::move(info));
  return out;
}

std::optional<ScoredItem> MetricsCore::add_instruction(const msg::Instruction& i, std::int64_t now_ns,
                                                       Outcome* outcome) {
  auto set = [&](Outcome o) {
    if (outcome) *outcome = o;
  };
  if (joined_.count(i.request_id) || waiting_.count(i.request_id)) {
    ++state(joined_.count(i.request_id) ? joined_[i.request_id] : i.run_id).duplicates;
    set(Outcome::kDuplicate);
    return std::nullopt;
  }
  auto q = queries_.find(i.request_id);
  if (q == queries_.end()) {
    if (waiting_.size() >= options_.max_waiting) waiting_.erase(waiting_.begin());
    waiting_.emplace(i.request_id, std::make_pair(i, now_ns));
    set(Outcome::kWaiting);
    return std::nullopt;
  }
  ScoredItem item = join(i, q->second, now_ns);
  queries_.erase(q);
  set(item.references.empty() ? Outcome::kUnscored : Outcome::kScored);
  return item;
}

ScoredItem MetricsCore::join(const msg::Instruction& i, const QueryInfo& q, std::int64_t now_ns) {
  ScoredItem item;
  item.request_id = i.request_id;
  item.run_id = q.run_id.empty() ? i.run_id : q.run_id;
  item.sample_id = q.sample_id;
  item.seq = i.seq;
  item.candidate = i.text;
  item.references = q.references;
  item.tokens = i.tokens;
  item.model_id = i.model_id;
  item.worker_id = i.worker_id;
  item.encode_ms = i.encode_ms;
  item.decode_ms = i.decode_ms;
  item.latency_ms = i.capture_time_ns > 0 ? static_cast<double>(now_ns - i.capture_time_ns) / 1e6 : 0.0;
  RunState& run = state(item.run_id);
  if (options_.referential && !q.scene_graph_json.empty()) {
    try {
      const sim::SceneGraph g = json::parse(q.scene_graph_json).get<sim::SceneGraph>();
      const int target = find_target_object(q.scene_graph_json, q.target);
      if (target < 0) {
        item.referential_reason = "no scene object matches the target box";
      } else {
        const auto r = sim::check_reference(g, target, item.candidate);
        item.referential = r.passes;
        item.referential_reason = r.reason;
        ++run.referential_checked;
        if (r.passes) ++run.referential_passed;
      }
    } catch (const std::exception& e) {
      item.referential_reason = std::string("scene graph unusable: ") + e.what();
    }
  }
  joined_[item.request_id] = item.run_id;
  if (run.model_id.empty()) run.model_id = item.model_id;
  if (item.references.empty())
    ++run.unscored;
  else
    run.items.push_back(item);
  return item;
}

void MetricsCore::add_run_control(const msg::RunControl& rc) {
  RunState& run = state(rc.run_id);
  if (rc.kind == msg::RunControlKind::kEnd) {
    run.ended = true;
    run.expected = rc.query_count;
  } else if (!run.ended) {
    run.expected = rc.query_count;
  }
}

void MetricsCore::count_rejected(const std::string& run_id) { ++state(run_id).rejected; }

const RunState* MetricsCore::run(const std::string& run_id) const {
  auto it = runs_.find(run_id);
  return it == runs_.end() ? nullptr : &it->second;
}

std::vector<std::string> MetricsCore::run_ids() const {
  std::vector<std::string> v;
  for (const auto& [id, r] : runs_) v.push_back(id);
  return v;
}

metrics::CorpusScores MetricsCore::scores(const std::string& run_id) const {
  const RunState* r = run(run_id);
  if (!r || r->items.empty()) return {};
  std::vector<metrics::CaptionItem> items;
  items.reserve(r->items.size());
  for (const auto& it : r->items) items.push_back({it.request_id, it.candidate, it.references});
  metrics::CorpusScores s = metrics::score_corpus(items, options_.score);
  if (r->referential_checked)
    s.referential_success =
        static_cast<double>(r->referential_passed) / static_cast<double>(r->referential_checked);
  return s;
}

msg::MetricReport MetricsCore::report(const std::string& run_id, std::int64_t now_ns) const {
  msg::MetricReport m;
  m.run_id = run_id;
  const RunState* r = run(run_id);
  if (!r) return m;
  const auto s = scores(run_id);
  m.sample_count = static_cast<std::uint32_t>(r->items.size());
  m.expected_count = r->ended ? r->expected : 0;
  m.rejected_count = r->rejected;
  m.bleu = s.bleu;
  m.rouge_l = s.rouge_l;
  m.meteor = s.meteor;
  m.cider = s.cider;
  m.referential_success = s.referential_success;
  m.final_report = r->complete();
  m.model_id = r->model_id;
  m.report_time_ns = now_ns;
  return m;
}

void MetricsCore::mark_final_published(const std::string& run_id) { state(run_id).final_published = true; }

void write_reports(const std::filesystem::path& dir, const metrics::CorpusScores& scores) {
  std::filesystem::create_directories(dir);
  for (auto [name, fmt] : {std::pair{"report.json", metrics::ReportFormat::kJson},
                           std::pair{"report.csv", metrics::ReportFormat::kCsv}}) {
    const auto path = dir / name;
    std::ofstream out(path);
    if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
    metrics::write_corpus_report(out, scores, fmt);
    if (!out) throw std::runtime_error(path.string() + ": write failed");
  }
}

// ---- the DDS loop ----------------------------------------------------------------------

namespace {

using Clock = std::chrono::steady_clock;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

// <out>/<run_id>/results.jsonl, one line per scored item, flushed as it comes.
class ResultFiles {
 public:
  explicit ResultFiles(std::filesystem::path out_dir) : out_dir_(std::move(out_dir)) {}

  std::filesystem::path run_dir(const std::string& run_id) const { return out_dir_ / safe_name(run_id); }
  bool enabled() const { return !out_dir_.empty(); }

  void append(const ScoredItem& item) {
    if (!enabled()) return;
    auto& f = files_[item.run_id];
    if (!f) {
      const auto path = run_dir(item.run_id) / "results.jsonl";
      std::filesystem::create_directories(path.parent_path());
      f = std::make_unique<std::ofstream>(path);
      if (!*f) throw std::runtime_error(path.string() + ": cannot open for writing");
    }
    *f << item.to_json().dump() << '\n';
    f->flush();
  }

  // Closes the run's results.jsonl and writes its report.json and report.csv.
  void finish(const std::string& run_id, const metrics::CorpusScores& scores) {
    if (!enabled()) return;
    if (auto it = files_.find(run_id); it != files_.end()) it->second.reset();
    write_reports(run_dir(run_id), scores);
  }

 private:
  std::filesystem::path out_dir_;
  std::map<std::string, std::unique_ptr<std::ofstream>> files_;
};

void print_examples(const RunState& r, int examples) {
  std::cout << "== examples (generated | references)\n";
  const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(examples), r.items.size());
  for (std::size_t k = 0; k < n; ++k) {
    const ScoredItem& it = r.items[k * r.items.size() / n];  // spread over the run
    std::cout << "[" << it.sample_id << "] " << it.candidate;
    if (it.referential) std::cout << "   (referential: " << (*it.referential ? "pass" : "fail") << ")";
    std::cout << "\n";
    for (const auto& ref : it.references) std::cout << "      ref: " << ref << "\n";
  }
}

void print_table(const msg::MetricReport& rep, const RunState& r, const metrics::CorpusScores& scores) {
  std::cout << "== aben-metrics: run " << rep.run_id << " (" << rep.sample_count << " of "
            << rep.expected_count << " queries, model " << (rep.model_id.empty() ? "?" : rep.model_id)
            << ")\n";
  if (scores.n_items) metrics::write_corpus_report(std::cout, scores, metrics::ReportFormat::kText);
  if (r.referential_checked)
    std::cout << "referential success: " << r.referential_passed << "/" << r.referential_checked << " = "
              << *scores.referential_success << "\n";
  std::cout.flush();
}

class MetricsLoop {
 public:
  explicit MetricsLoop(const MetricsConfig& c)
      : c_(c),
        node_(msg::ComponentKind::kMetrics, c.common, c.handle_signals),
        query_topic_(node_.participant()),
        instruction_topic_(node_.participant()),
        control_topic_(node_.participant()),
        report_topic_(node_.participant()),
        queries_(node_.participant(), query_topic_, dds::reader_qos(dds::topics::kFetchQuery),
                 node_.partitions()),
        instructions_(node_.participant(), instruction_topic_, dds::reader_qos(dds::topics::kInstruction),
                      node_.partitions()),
        control_(node_.participant(), control_topic_, dds::reader_qos(dds::topics::kRunControl),
                 node_.partitions()),
        reports_(node_.participant(), report_topic_, dds::writer_qos(dds::topics::kMetricReport),
                 node_.partitions()),
        waitset_(node_.participant()),
        core_(c.options),
        files_(c.out_dir) {
    waitset_.attach(queries_.data_condition(), kQueries);
    waitset_.attach(instructions_.data_condition(), kInstructions);
    waitset_.attach(control_.data_condition(), kControl);
    node_.attach_stop(waitset_, kStop);
  }

  MetricsSummary run() {
    node_.set_state(msg::ComponentState::kRunning);
    log::info("scoring instructions on partition '", c_.common.partition, "'");
    while (!node_.stop_requested()) {
      waitset_.wait(std::max(next_wake(), std::chrono::nanoseconds(1000000)));
      if (node_.stop_requested()) break;
      take_control();
      queries_.take_all(
          [&](msg::FetchQuery&& q) {
            isolated("query '" + q.request_id + "'", [&] {
              for (const auto& item : core_.add_query(q)) record(item);
            });
          },
          [&](const std::string& reason) {
            node_.status().rejected(reason);
            log::warn(reason);
          });
      take_instructions();
      node_.status().set_queue_length(static_cast<std::uint32_t>(core_.waiting()));
      publish_due();
      if (c_.runs > 0 && summary_.final_reports >= c_.runs) break;
    }
    summary_.interrupted = node_.stop_requested();
    return summary_;
  }

 private:
  enum : dds_attach_t { kQueries = 1, kInstructions, kControl, kStop };

  // The heartbeat period, or sooner when a running report is due.
  std::chrono::nanoseconds next_wake() {
    auto timeout = node_.heartbeat();
    const auto now = Clock::now();
    for (const auto& [id, t] : next_report_)
      timeout = std::min(timeout, std::chrono::duration_cast<std::chrono::nanoseconds>(t - now));
    return timeout;
  }

  void take_control() {
    control_.take_all(
        [&](msg::RunControl&& rc) {
          core_.add_run_control(rc);
          last_activity_[rc.run_id] = Clock::now();
          if (rc.kind == msg::RunControlKind::kEnd)
            log::info("run '", rc.run_id, "' ended: ", rc.query_count, " queries");
        },
        [&](const std::string& reason) { reject(reason); });
  }

  void reject(const std::string& reason) {
    ++summary_.rejected;
    node_.status().rejected(reason);
    log::warn(reason);
  }

  void take_instructions() {
    instructions_.take_all(
        [&](msg::Instruction&& ins) { isolated("instruction '" + ins.request_id + "'", [&] { add(ins); }); },
        [&](const std::string& reason) { reject(reason); });
  }

  void add(const msg::Instruction& ins) {
    const auto t0 = Clock::now();
    MetricsCore::Outcome outcome;
    auto item = core_.add_instruction(ins, component::now_ns(), &outcome);
    if (outcome == MetricsCore::Outcome::kDuplicate) {
      ++summary_.duplicates;
      log::debug("request '", ins.request_id, "' already scored: duplicate from ", ins.worker_id, " dropped");
    }
    if (item) {
      record(*item);
      node_.status().processed(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    if (!next_report_.count(ins.run_id))
      next_report_[ins.run_id] = Clock::now() + seconds(c_.report_period_s);
  }

  // One sample's or one run's work: what goes wrong there is its own, never the loop's.
  template <typename Work>
  void isolated(const std::string& what, Work&& work) {
    try {
      work();
    } catch (const std::exception& e) {
      reject(what + ": " + e.what());
    }
  }

  void record(const ScoredItem& item) {
    ++summary_.scored;
    last_activity_[item.run_id] = Clock::now();
    files_.append(item);
  }

  // Final reports of complete (or, after RUN_END, silent) runs; running reports every period.
  void publish_due() {
    const auto now = Clock::now();
    for (const auto& run_id : core_.run_ids()) {
      const RunState* r = core_.run(run_id);
      if (r->final_published) continue;
      const bool timed_out = r->ended && c_.final_timeout_s > 0 && last_activity_.count(run_id) &&
                             now - last_activity_[run_id] > seconds(c_.final_timeout_s);
      if (r->complete() || timed_out) {
        isolated("run '" + run_id + "'", [&] { publish(run_id, timed_out); });
        next_report_.erase(run_id);
      } else if (next_report_.count(run_id) && now >= next_report_[run_id]) {
        isolated("run '" + run_id + "'", [&] { publish(run_id, false); });
        next_report_[run_id] = now + seconds(c_.report_period_s);
      }
    }
  }

  void publish(const std::string& run_id, bool force_final) {
    msg::MetricReport rep = core_.report(run_id, component::now_ns());
    if (force_final && !rep.final_report) {
      log::warn("run '", run_id, "': only ", rep.sample_count, " of ", rep.expected_count,
                " results arrived; publishing the final report anyway");
      rep.final_report = true;
    }
    reports_.write(rep);
    if (!rep.final_report) return;
    core_.mark_final_published(run_id);
    ++summary_.final_reports;
    const RunState& r = *core_.run(run_id);
    const auto scores = core_.scores(run_id);
    files_.finish(run_id, scores);
    log::info("run '", run_id, "' complete: ", rep.sample_count, " scored, ", r.duplicates, " duplicate(s), ",
              r.rejected, " rejected");
    if (c_.examples > 0 && !r.items.empty()) print_examples(r, c_.examples);
    if (c_.print_table) print_table(rep, r, scores);
  }

  const MetricsConfig& c_;
  component::Node node_;
  dds::Topic<msg::FetchQuery> query_topic_;
  dds::Topic<msg::Instruction> instruction_topic_;
  dds::Topic<msg::RunControl> control_topic_;
  dds::Topic<msg::MetricReport> report_topic_;
  dds::Reader<msg::FetchQuery> queries_;
  dds::Reader<msg::Instruction> instructions_;
  dds::Reader<msg::RunControl> control_;
  dds::Writer<msg::MetricReport> reports_;
  dds::WaitSet waitset_;
  MetricsCore core_;
  ResultFiles files_;
  MetricsSummary summary_;
  std::map<std::string, Clock::time_point> last_activity_, next_report_;
};

}  // namespace

MetricsSummary run_metrics(const MetricsConfig& c) {
  MetricsLoop loop(c);
  return loop.run();
}

}  // namespace aben::metrics_component
