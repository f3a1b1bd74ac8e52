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

MetricsSummary run_metrics(const MetricsConfig& c) {
  using Clock = std::chrono::steady_clock;
  component::Node node(msg::ComponentKind::kMetrics, c.common, c.handle_signals);
  auto& part = node.participant();
  const auto& parts = node.partitions();
  dds::Topic<msg::FetchQuery> query_topic(part);
  dds::Topic<msg::Instruction> instruction_topic(part);
  dds::Topic<msg::RunControl> control_topic(part);
  dds::Topic<msg::MetricReport> report_topic(part);
  dds::Reader<msg::FetchQuery> queries(part, query_topic, dds::reader_qos(dds::topics::kFetchQuery), parts);
  dds::Reader<msg::Instruction> instructions(part, instruction_topic,
                                             dds::reader_qos(dds::topics::kInstruction), parts);
  dds::Reader<msg::RunControl> control(part, control_topic, dds::reader_qos(dds::topics::kRunControl), parts);
  dds::Writer<msg::MetricReport> reports(part, report_topic, dds::writer_qos(dds::topics::kMetricReport),
                                         parts);

  enum : dds_attach_t { kQueries = 1, kInstructions, kControl, kStop };
  dds::WaitSet ws(part);
  ws.attach(queries.data_condition(), kQueries);
  ws.attach(instructions.data_condition(), kInstructions);
  ws.attach(control.data_condition(), kControl);
  node.attach_stop(ws, kStop);

  MetricsCore core(c.options);
  MetricsSummary summary;
  std::map<std::string, std::unique_ptr<std::ofstream>> jsonl;
  std::map<std::string, Clock::time_point> last_activity, next_report;
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(c.report_period_s));
  const auto final_timeout =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(c.final_timeout_s));

  auto run_dir = [&](const std::string& run_id) { return c.out_dir / safe_name(run_id); };
  auto write_item = [&](const ScoredItem& item) {
    ++summary.scored;
    last_activity[item.run_id] = Clock::now();
    if (c.out_dir.empty()) return;
    auto& f = jsonl[item.run_id];
    if (!f) {
      std::filesystem::create_directories(run_dir(item.run_id));
      f = std::make_unique<std::ofstream>(run_dir(item.run_id) / "results.jsonl");
      if (!*f)
        throw std::runtime_error((run_dir(item.run_id) / "results.jsonl").string() +
                                 ": cannot open for writing");
    }
    *f << item.to_json().dump() << '\n';
    f->flush();
  };
  auto publish = [&](const std::string& run_id, bool force_final) {
    msg::MetricReport rep = core.report(run_id, component::now_ns());
    if (force_final && !rep.final_report) {
      log::warn("run '", run_id, "': only ", rep.sample_count, " of ", rep.expected_count,
                " results arrived; publishing the final report anyway");
      rep.final_report = true;
    }
    reports.write(rep);
    if (!rep.final_report) return;
    core.mark_final_published(run_id);
    ++summary.final_reports;
    const RunState* r = core.run(run_id);
    const auto scores = core.scores(run_id);
    if (!c.out_dir.empty()) {
      if (auto it = jsonl.find(run_id); it != jsonl.end()) it->second.reset();
      write_reports(run_dir(run_id), scores);
    }
    log::info("run '", run_id, "' complete: ", rep.sample_count, " scored, ", r->duplicates,
              " duplicate(s), ", r->rejected, " rejected");
    if (c.examples > 0 && r && !r->items.empty()) {
      std::cout << "== examples (generated | references)\n";
      const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(c.examples), r->items.size());
      for (std::size_t k = 0; k < n; ++k) {
        const ScoredItem& it = r->items[k * r->items.size() / n];  // spread over the run
        std::cout << "[" << it.sample_id << "] " << it.candidate;
        if (it.referential) std::cout << "   (referential: " << (*it.referential ? "pass" : "fail") << ")";
        std::cout << "\n";
        for (const auto& ref : it.references) std::cout << "      ref: " << ref << "\n";
      }
    }
    if (c.print_table) {
      std::cout << "== aben-metrics: run " << run_id << " (" << rep.sample_count << " of "
                << rep.expected_count << " queries, model " << (rep.model_id.empty() ? "?" : rep.model_id)
                << ")\n";
      if (scores.n_items) metrics::write_corpus_report(std::cout, scores, metrics::ReportFormat::kText);
      if (r->referential_checked)
        std::cout << "referential success: " << r->referential_passed << "/" << r->referential_checked
                  << " = " << *scores.referential_success << "\n";
      std::cout.flush();
    }
  };

  node.set_state(msg::ComponentState::kRunning);
  log::info("scoring instructions on partition '", c.common.partition, "'");
  while (!node.stop_requested()) {
    auto timeout = node.heartbeat();
    const auto now0 = Clock::now();
    for (const auto& [id, t] : next_report)
      timeout = std::min(timeout, std::chrono::duration_cast<std::chrono::nanoseconds>(t - now0));
    ws.wait(std::max(timeout, std::chrono::nanoseconds(1000000)));
    if (node.stop_requested()) break;

    for (auto& rc : control.take().samples) {
      core.add_run_control(rc);
      last_activity[rc.run_id] = Clock::now();
      if (rc.kind == msg::RunControlKind::kEnd)
        log::info("run '", rc.run_id, "' ended: ", rc.query_count, " queries");
    }
    for (;;) {
      auto got = queries.take();
      if (got.samples.empty() && got.rejected.empty()) break;
      for (const auto& r : got.rejected) {
        node.status().rejected(r);
        log::warn(r);
      }
      for (const auto& q : got.samples)
        for (const auto& item : core.add_query(q)) write_item(item);
    }
    for (;;) {
      auto got = instructions.take();
      if (got.samples.empty() && got.rejected.empty()) break;
      for (const auto& r : got.rejected) {
        node.status().rejected(r);
        ++summary.rejected;
        log::warn(r);
      }
      for (const auto& ins : got.samples) {
        const auto t0 = Clock::now();
        MetricsCore::Outcome outcome;
        auto item = core.add_instruction(ins, component::now_ns(), &outcome);
        if (outcome == MetricsCore::Outcome::kDuplicate) {
          ++summary.duplicates;
          log::debug("request '", ins.request_id, "' already scored: duplicate from ", ins.worker_id,
                     " dropped");
        }
        if (item) {
          write_item(*item);
          node.status().processed(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        }
        if (!next_report.count(ins.run_id)) next_report[ins.run_id] = Clock::now() + period;
      }
    }
    node.status().set_queue_length(static_cast<std::uint32_t>(core.waiting()));

    const auto now = Clock::now();
    for (const auto& run_id : core.run_ids()) {
      const RunState* r = core.run(run_id);
      if (r->final_published) continue;
      const bool timed_out = r->ended && c.final_timeout_s > 0 && last_activity.count(run_id) &&
                             now - last_activity[run_id] > final_timeout;
      if (r->complete() || timed_out) {
        publish(run_id, timed_out);
        next_report.erase(run_id);
      } else if (next_report.count(run_id) && now >= next_report[run_id]) {
        publish(run_id, false);
        next_report[run_id] = now + period;
      }
    }
    if (c.runs > 0 && summary.final_reports >= c.runs) break;
  }
  summary.interrupted = node.stop_requested();
  return summary;
}

}  // namespace aben::metrics_component
