#include "metrics/metrics_component.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>
#include <tuple>
#include <utility>

#include "aben/metrics/report.hpp"
#include "aben/metrics/wordnet.hpp"
#include "aben/sim/referential.hpp"
#include "aben/sim/scene_graph.hpp"
#include "aben/util/atomic_file.hpp"
#include "aben/util/log.hpp"
#include "aben/util/rate_limit.hpp"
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

namespace {

std::size_t strings_bytes(const std::vector<std::string>& v) {
  std::size_t n = 0;
  for (const std::string& s : v) n += s.size() + sizeof(std::string);
  return n;
}

// The bytes an instruction holds while it waits (its attention is not kept).
std::size_t instruction_bytes(const msg::Instruction& i) {
  return sizeof(msg::Instruction) + i.request_id.size() + i.run_id.size() + i.text.size() +
         strings_bytes(i.tokens) + i.model_id.size() + i.worker_id.size();
}

msg::Instruction without_attention(const msg::Instruction& i) {
  msg::Instruction slim = i;
  slim.linguistic_attention.resize(0, 0);
  slim.visual_attention = {};
  return slim;
}

}  // namespace

std::uint64_t RunState::missing() const {
  const std::uint64_t want =
      std::max<std::uint64_t>({expected, planned, static_cast<std::uint64_t>(query_ids.size())});
  return want > results() ? want - results() : 0;
}

std::vector<std::string> RunState::incomplete_reasons() const {
  std::vector<std::string> why;
  auto count = [](std::uint64_t n) { return std::to_string(n); };
  if (!ended) why.push_back("no RUN_END");
  if (end_counts.size() > 1) {
    std::string s = "RUN_END markers disagree:";
    for (std::uint32_t c : end_counts) {
      s += ' ';
      s += count(c);
    }
    why.push_back(s);
  }
  if (ended && started && planned > 0 && planned != expected)
    why.push_back("RUN_END counts " + count(expected) + " queries, RUN_START planned " + count(planned));
  if (ended && query_ids.size() != expected)
    why.push_back("RUN_END counts " + count(expected) + " queries, " + count(query_ids.size()) + " seen");
  if (const auto m = missing(); m > 0) why.push_back(count(m) + " queries without a result");
  if (queries_dropped > 0)
    why.push_back(count(queries_dropped) + " queries dropped over the pending-bytes cap");
  if (scene_graphs_dropped > 0)
    why.push_back(count(scene_graphs_dropped) +
                  " scene graphs dropped: the referential check covers fewer queries");
  return why;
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

RunState* MetricsCore::existing(const std::string& run_id) {
  auto it = runs_.find(run_id);
  return it == runs_.end() ? nullptr : &it->second;
}

void MetricsCore::reject(std::string reason_class, std::string message) {
  // Bounded: the loop takes them every turn; a flood between two turns keeps the first ones.
  if (rejections_.size() < 10000) rejections_.push_back({std::move(reason_class), std::move(message)});
}

std::vector<Rejection> MetricsCore::take_rejections() { return std::exchange(rejections_, {}); }

bool MetricsCore::reserve(const std::string& run_id, std::size_t bytes) {
  RunState& run = state(run_id);
  if (run.pending_bytes + bytes > options_.max_pending_bytes_per_run ||
      pending_bytes_ + bytes > options_.max_pending_bytes)
    return false;
  run.pending_bytes += bytes;
  pending_bytes_ += bytes;
  return true;
}

void MetricsCore::release(const std::string& run_id, std::size_t bytes) {
  if (RunState* run = existing(run_id)) run->pending_bytes -= std::min(run->pending_bytes, bytes);
  pending_bytes_ -= std::min(pending_bytes_, bytes);
}

std::vector<ScoredItem> MetricsCore::add_query(const msg::FetchQuery& q) {
  std::vector<ScoredItem> out;
  if (joined_.count(q.request_id)) return out;  // a re-sent query of a scored request
  RunState& run = state(q.run_id);
  if (run.final_published) {
    ++run.late;
    reject("late", "query '" + log::clip(q.request_id) + "' of run '" + log::clip(q.run_id) +
                       "' after its final report: dropped");
    return out;
  }
  run.query_ids.insert(q.request_id);
  const bool scene_graph_too_big = q.scene_graph_json.size() > options_.max_scene_graph_bytes;
  // Never copied when too big: the copy alone would be the attack's memory.
  QueryInfo info{q.run_id,
                 q.sample_id,
                 q.seq,
                 q.references,
                 scene_graph_too_big ? std::string() : q.scene_graph_json,
                 q.target,
                 0};
  if (scene_graph_too_big) {
    ++run.scene_graphs_dropped;
    reject("scene-graph", "query '" + log::clip(q.request_id) + "': scene graph of " +
                              std::to_string(q.scene_graph_json.size()) + " bytes over the limit of " +
                              std::to_string(options_.max_scene_graph_bytes) + ": dropped");
  }
  auto w = waiting_.find(q.request_id);
  if (w != waiting_.end()) {
    ScoredItem item = join(w->second.instruction, info, w->second.received_ns);
    release(w->second.instruction.run_id, w->second.bytes);
    waiting_.erase(w);
    out.push_back(std::move(item));
    return out;
  }
  if (auto old = queries_.find(q.request_id); old != queries_.end()) {  // a re-sent query
    release(old->second.run_id, old->second.bytes);
    queries_.erase(old);
  }
  const std::size_t fixed = sizeof(QueryInfo) + q.request_id.size() + q.run_id.size() + q.sample_id.size() +
                            strings_bytes(q.references);
  info.bytes = fixed + info.scene_graph_json.size();
  if (!reserve(q.run_id, info.bytes)) {
    if (!info.scene_graph_json.empty() && reserve(q.run_id, fixed)) {
      ++run.scene_graphs_dropped;
      reject("pending-cap", "query '" + log::clip(q.request_id) +
                                "': pending bytes at their cap: its scene graph is dropped");
      info.scene_graph_json = std::string();
      info.bytes = fixed;
    } else {
      ++run.queries_dropped;
      reject("pending-cap", "query '" + log::clip(q.request_id) + "': pending bytes at their cap: dropped");
      return out;
    }
  }
  queries_.insert_or_assign(q.request_id, std::move(info));
  return out;
}

std::optional<ScoredItem> MetricsCore::add_instruction(const msg::Instruction& i, std::int64_t now_ns,
                                                       Outcome* outcome) {
  auto set = [&](Outcome o) {
    if (outcome) *outcome = o;
  };
  if (RunState* run = existing(i.run_id); run && run->final_published) {
    ++run->late;
    reject("late", "instruction '" + log::clip(i.request_id) + "' of run '" + log::clip(i.run_id) +
                       "' after its final report: dropped");
    set(Outcome::kRejected);
    return std::nullopt;
  }
  if (options_.require_announced_workers && !announced(i.worker_id)) {
    // Perhaps only ahead of its worker's first heartbeat: held, not trusted, not a duplicate.
    if (held_.size() >= options_.max_held) {
      ++unannounced_rejected_;
      if (RunState* run = existing(i.run_id)) ++run->unannounced;
      reject("unannounced", "instruction '" + log::clip(i.request_id) + "' from unannounced worker '" +
                                log::clip(i.worker_id) + "' (hold full): rejected");
      set(Outcome::kRejected);
      return std::nullopt;
    }
    msg::Instruction slim = without_attention(i);
    const std::size_t bytes = instruction_bytes(slim);
    pending_bytes_ += bytes;  // counted in all only: its run id is the sender's claim
    held_.emplace(i.worker_id, PendingInstruction{std::move(slim), now_ns, bytes});
    set(Outcome::kHeld);
    return std::nullopt;
  }
  return add_announced(i, now_ns, outcome);
}

std::optional<ScoredItem> MetricsCore::add_announced(const msg::Instruction& i, std::int64_t now_ns,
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
    if (waiting_.size() >= options_.max_waiting) {
      release(waiting_.begin()->second.instruction.run_id, waiting_.begin()->second.bytes);
      waiting_.erase(waiting_.begin());
    }
    msg::Instruction slim = without_attention(i);
    const std::size_t bytes = instruction_bytes(slim);
    if (!reserve(i.run_id, bytes)) {
      reject("pending-cap",
             "instruction '" + log::clip(i.request_id) + "': pending bytes at their cap: dropped");
      set(Outcome::kRejected);
      return std::nullopt;
    }
    waiting_.emplace(i.request_id, PendingInstruction{std::move(slim), now_ns, bytes});
    set(Outcome::kWaiting);
    return std::nullopt;
  }
  ScoredItem item = join(i, q->second, now_ns);
  release(q->second.run_id, q->second.bytes);
  queries_.erase(q);
  set(item.references.empty() ? Outcome::kUnscored : Outcome::kScored);
  return item;
}

std::vector<ScoredItem> MetricsCore::add_worker_status(const msg::ComponentStatus& s, std::int64_t now_ns) {
  std::vector<ScoredItem> out;
  if (s.kind != msg::ComponentKind::kDecoder ||
      (s.state != msg::ComponentState::kRunning && s.state != msg::ComponentState::kIdle))
    return out;
  if (!announced_.count(s.instance_id)) {
    if (announced_.size() >= options_.max_announced) {
      reject("announce-cap", "decoder '" + log::clip(s.instance_id) + "' not announced: already " +
                                 std::to_string(announced_.size()) + " decoders");
      return out;
    }
    announced_.insert(s.instance_id);
  }
  auto [first, last] = held_.equal_range(s.instance_id);
  std::vector<PendingInstruction> released;
  for (auto it = first; it != last; ++it) released.push_back(std::move(it->second));
  held_.erase(first, last);
  for (const PendingInstruction& p : released) {
    pending_bytes_ -= std::min(pending_bytes_, p.bytes);
    if (auto item = add_announced(p.instruction, std::max(now_ns, p.received_ns), nullptr))
      out.push_back(std::move(*item));
  }
  return out;
}

void MetricsCore::expire_held(std::int64_t now_ns) {
  const auto grace = static_cast<std::int64_t>(options_.announce_grace_s * 1e9);
  for (auto it = held_.begin(); it != held_.end();) {
    if (now_ns - it->second.received_ns < grace) {
      ++it;
      continue;
    }
    const msg::Instruction& i = it->second.instruction;
    ++unannounced_rejected_;
    if (RunState* run = existing(i.run_id)) ++run->unannounced;
    reject("unannounced", "instruction '" + log::clip(i.request_id) + "' from worker '" +
                              log::clip(i.worker_id) +
                              "', never announced by a decoder heartbeat: rejected, not scored");
    pending_bytes_ -= std::min(pending_bytes_, it->second.bytes);
    it = held_.erase(it);
  }
}

ScoredItem MetricsCore::join(const msg::Instruction& i, const QueryInfo& q, std::int64_t now_ns) {
  ScoredItem item;
  item.request_id = i.request_id;
  item.run_id = q.run_id.empty() ? i.run_id : q.run_id;
  item.sample_id = q.sample_id;
  item.seq = q.seq;  // the query's position in its run: the order of the report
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
    if (std::find(run.end_counts.begin(), run.end_counts.end(), rc.query_count) == run.end_counts.end())
      run.end_counts.push_back(rc.query_count);
    // RUN_ENDs that disagree: wait for the most, so none of the run's results is cut off.
    run.expected = *std::max_element(run.end_counts.begin(), run.end_counts.end());
  } else {
    run.started = true;
    run.planned = rc.query_count;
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

std::vector<ScoredItem> MetricsCore::items_in_query_order(const std::string& run_id) const {
  const RunState* r = run(run_id);
  if (!r) return {};
  std::vector<ScoredItem> items = r->items;
  std::sort(items.begin(), items.end(), [](const ScoredItem& a, const ScoredItem& b) {
    return std::tie(a.seq, a.request_id) < std::tie(b.seq, b.request_id);
  });
  return items;
}

metrics::CorpusScores MetricsCore::scores(const std::string& run_id) const {
  const RunState* r = run(run_id);
  if (!r || r->items.empty()) return {};
  std::vector<metrics::CaptionItem> items;
  items.reserve(r->items.size());
  for (const auto& it : items_in_query_order(run_id))
    items.push_back({it.request_id, it.candidate, it.references});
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
  m.rejected_count = static_cast<std::uint32_t>(r->rejected + r->unannounced);
  m.bleu = s.bleu;
  m.rouge_l = s.rouge_l;
  m.meteor = s.meteor;
  m.cider = s.cider;
  m.referential_success = s.referential_success;
  m.final_report = r->all_arrived();
  m.model_id = r->model_id;
  m.report_time_ns = now_ns;
  return m;
}

void MetricsCore::mark_final_published(const std::string& run_id) {
  state(run_id).final_published = true;
  // Nothing of a finished run waits any longer: its memory goes back.
  for (auto it = queries_.begin(); it != queries_.end();)
    if (it->second.run_id == run_id) {
      release(run_id, it->second.bytes);
      it = queries_.erase(it);
    } else {
      ++it;
    }
  for (auto it = waiting_.begin(); it != waiting_.end();)
    if (it->second.instruction.run_id == run_id) {
      release(run_id, it->second.bytes);
      it = waiting_.erase(it);
    } else {
      ++it;
    }
}

json completeness_json(const RunState& r) {
  return json{{"complete", r.complete()},
              {"missing", r.missing()},
              {"reasons", r.incomplete_reasons()},
              {"planned", r.planned},
              {"expected", r.expected},
              {"queries_seen", r.query_ids.size()},
              {"scored", r.items.size()},
              {"unscored", r.unscored},
              {"duplicates", r.duplicates},
              {"rejected", r.rejected},
              {"unannounced", r.unannounced},
              {"late", r.late},
              {"scene_graphs_dropped", r.scene_graphs_dropped},
              {"queries_dropped", r.queries_dropped}};
}

void write_reports(const std::filesystem::path& dir, const metrics::CorpusScores& scores, const json& extra,
                   const std::string& suffix) {
  std::filesystem::create_directories(dir);
  std::ostringstream js, csv;
  metrics::write_corpus_report(js, scores, metrics::ReportFormat::kJson);
  json report = json::parse(js.str());
  for (const auto& [k, v] : extra.items()) report[k] = v;
  metrics::write_corpus_report(csv, scores, metrics::ReportFormat::kCsv);
  util::write_file_atomically(dir / ("report.json" + suffix), report.dump(1) + "\n");
  util::write_file_atomically(dir / ("report.csv" + suffix), csv.str());
}

ResultFiles::ResultFiles(std::filesystem::path out_dir) : out_dir_(std::move(out_dir)) {}
ResultFiles::~ResultFiles() = default;

std::filesystem::path ResultFiles::run_dir(const std::string& run_id) const {
  return out_dir_ / safe_name(run_id);
}

void ResultFiles::append(const ScoredItem& item) {
  if (!enabled()) return;
  auto& f = files_[item.run_id];
  if (!f) {
    const auto path = run_dir(item.run_id) / (std::string("results.jsonl") + kPartialSuffix);
    std::filesystem::create_directories(path.parent_path());
    f = std::make_unique<std::ofstream>(path);
    if (!*f) throw std::runtime_error(path.string() + ": cannot open for writing");
  }
  *f << item.to_json().dump() << '\n';
  f->flush();
}

void ResultFiles::finish(const std::string& run_id, const metrics::CorpusScores& scores,
                         const nlohmann::json& completeness) {
  if (!enabled()) return;
  if (auto it = files_.find(run_id); it != files_.end()) files_.erase(it);  // closes it
  const auto dir = run_dir(run_id);
  std::filesystem::create_directories(dir);
  // Read back from the file, not memory: results without references (live queries) are not kept.
  const auto partial = dir / (std::string("results.jsonl") + kPartialSuffix);
  std::vector<std::pair<std::pair<std::uint64_t, std::string>, std::string>> rows;
  std::ifstream in(partial);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const json j = json::parse(line);
    rows.push_back({{j.at("seq").get<std::uint64_t>(), j.at("id").get<std::string>()}, std::move(line)});
  }
  std::sort(rows.begin(), rows.end());
  std::string lines;
  for (const auto& [order, line] : rows) {
    lines += line;
    lines += '\n';
  }
  util::write_file_atomically(partial, lines);
  write_reports(dir, scores, completeness, kPartialSuffix);
  // report.json last: its final name says the run's files are all final.
  for (const char* name : {"results.jsonl", "report.csv", "report.json"})
    std::filesystem::rename(dir / (std::string(name) + kPartialSuffix), dir / name);
}

// ---- the DDS loop ----------------------------------------------------------------------

namespace {

using Clock = std::chrono::steady_clock;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

void print_examples(const std::vector<ScoredItem>& items, int examples) {
  std::cout << "== examples (generated | references)\n";
  const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(examples), items.size());
  for (std::size_t k = 0; k < n; ++k) {
    const ScoredItem& it = items[k * items.size() / n];  // spread over the run
    std::cout << "[" << it.sample_id << "] " << it.candidate;
    if (it.referential) std::cout << "   (referential: " << (*it.referential ? "pass" : "fail") << ")";
    std::cout << "\n";
    for (const auto& ref : it.references) std::cout << "      ref: " << ref << "\n";
  }
}

void print_table(const msg::MetricReport& rep, const RunState& r, const metrics::CorpusScores& scores) {
  std::cout << "== aben-metrics: run " << rep.run_id << " (" << rep.sample_count << " of "
            << rep.expected_count << " queries, model " << (rep.model_id.empty() ? "?" : rep.model_id) << ")"
            << (r.complete() ? "" : " INCOMPLETE") << "\n";
  if (!r.complete()) {
    std::cout << "INCOMPLETE: " << r.missing() << " missing;";
    for (const std::string& why : r.incomplete_reasons()) std::cout << " " << why << ";";
    std::cout << "\n";
  }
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
        status_topic_(node_.participant()),
        report_topic_(node_.participant()),
        queries_(node_.participant(), query_topic_, dds::reader_qos(dds::topics::kFetchQuery),
                 node_.partitions()),
        instructions_(node_.participant(), instruction_topic_, dds::reader_qos(dds::topics::kInstruction),
                      node_.partitions()),
        control_(node_.participant(), control_topic_, dds::reader_qos(dds::topics::kRunControl),
                 node_.partitions()),
        statuses_(node_.participant(), status_topic_, dds::reader_qos(dds::topics::kComponentStatus),
                  node_.partitions()),
        reports_(node_.participant(), report_topic_, dds::writer_qos(dds::topics::kMetricReport),
                 node_.partitions()),
        waitset_(node_.participant()),
        core_(c.options),
        files_(c.out_dir) {
    waitset_.attach(queries_.data_condition(), kQueries);
    waitset_.attach(instructions_.data_condition(), kInstructions);
    waitset_.attach(control_.data_condition(), kControl);
    waitset_.attach(statuses_.data_condition(), kStatus);
    node_.attach_stop(waitset_, kStop);
  }

  MetricsSummary run() {
    node_.set_state(msg::ComponentState::kRunning);
    log::info("scoring instructions on partition '", c_.common.partition, "'");
    while (!node_.stop_requested()) {
      waitset_.wait(std::max(next_wake(), std::chrono::nanoseconds(1000000)));
      if (node_.stop_requested()) break;
      take_statuses();
      take_control();
      take_queries();
      take_instructions();
      core_.expire_held(component::now_ns());
      log_rejections();
      node_.status().set_queue_length(static_cast<std::uint32_t>(core_.waiting() + core_.held()));
      publish_due();
      if (c_.runs > 0 && summary_.final_reports >= c_.runs) break;
    }
    summary_.interrupted = node_.stop_requested();
    summary_.unannounced = core_.unannounced_rejected();
    rusage usage{};
    if (::getrusage(RUSAGE_SELF, &usage) == 0) summary_.max_rss_kib = usage.ru_maxrss;
    return summary_;
  }

 private:
  enum : dds_attach_t { kQueries = 1, kInstructions, kControl, kStatus, kStop };

  // The heartbeat period, or sooner when a running report is due.
  std::chrono::nanoseconds next_wake() {
    auto timeout = node_.heartbeat();
    const auto now = Clock::now();
    for (const auto& [id, t] : next_report_)
      timeout = std::min(timeout, std::chrono::duration_cast<std::chrono::nanoseconds>(t - now));
    return timeout;
  }

  // One at a time: a query may carry a large image and scene graph, and a batch of them
  // converted at once was most of the memory a flood of big queries cost.
  void take_queries() {
    for (;;) {
      auto got = queries_.take(1);
      if (got.samples.empty() && got.rejected.empty()) return;
      for (const auto& reason : got.rejected) reject("malformed query", reason);
      for (const msg::FetchQuery& q : got.samples)
        isolated("query '" + log::clip(q.request_id) + "'", [&] {
          for (const auto& item : core_.add_query(q)) record(item);
        });
    }
  }

  void take_control() {
    control_.take_all(
        [&](msg::RunControl&& rc) {
          core_.add_run_control(rc);
          last_activity_[rc.run_id] = Clock::now();
          if (rc.kind == msg::RunControlKind::kEnd)
            log::info("run '", rc.run_id, "' ended: ", rc.query_count, " queries");
        },
        [&](const std::string& reason) { reject("malformed run marker", reason); });
  }

  // Heartbeats announce the decoders whose instructions may be scored.
  void take_statuses() {
    statuses_.take_all(
        [&](msg::ComponentStatus&& st) {
          const bool was = core_.announced(st.instance_id);
          for (const auto& item : core_.add_worker_status(st, component::now_ns())) record(item);
          if (!was && core_.announced(st.instance_id)) log::info("decoder '", st.instance_id, "' announced");
        },
        [&](const std::string& reason) { warn_limited("malformed heartbeat", reason); });
  }

  void reject(const std::string& reason_class, const std::string& reason) {
    ++summary_.rejected;
    node_.status().rejected(reason);
    warn_limited(reason_class, reason);
  }

  // At most one line per class per second: a flood of bad messages is not a flood of lines.
  void warn_limited(const std::string& reason_class, const std::string& message) {
    if (const auto d = log_limit_.admit(reason_class); d.emit)
      log::warn(message, util::RateLimiter::more_like_it(d.suppressed));
  }

  void log_rejections() {
    for (const Rejection& r : core_.take_rejections()) {
      if (r.reason_class == "unannounced") {
        ++summary_.rejected;
        node_.status().rejected(r.message);
      }
      warn_limited(r.reason_class, r.message);
    }
    for (const auto& [cls, n] : log_limit_.drain()) log::warn("... and ", n, " more like it (", cls, ")");
  }

  void take_instructions() {
    instructions_.take_all(
        [&](msg::Instruction&& ins) { isolated("instruction '" + ins.request_id + "'", [&] { add(ins); }); },
        [&](const std::string& reason) { reject("malformed instruction", reason); });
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
    // Not for what is held or rejected: a forged run id gets no running reports.
    if (outcome != MetricsCore::Outcome::kHeld && outcome != MetricsCore::Outcome::kRejected &&
        !next_report_.count(ins.run_id))
      next_report_[ins.run_id] = Clock::now() + seconds(c_.report_period_s);
  }

  // One sample's or one run's work: what goes wrong there is its own, never the loop's.
  template <typename Work>
  void isolated(const std::string& what, Work&& work) {
    try {
      work();
    } catch (const std::exception& e) {
      reject("failed", what + ": " + e.what());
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
      if (r->all_arrived() || timed_out) {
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
    ++summary_.final_reports;
    core_.mark_final_published(run_id);  // once, even when writing the files fails
    const RunState& r = *core_.run(run_id);
    const auto items = core_.items_in_query_order(run_id);
    const auto scores = core_.scores(run_id);
    files_.finish(run_id, scores, completeness_json(r));
    if (!r.complete()) {
      ++summary_.incomplete_reports;
      std::string why;
      for (const std::string& w : r.incomplete_reasons()) {
        why += "; ";
        why += w;
      }
      log::warn("run '", run_id, "' INCOMPLETE: ", r.missing(), " missing", why);
    }
    log::info("run '", run_id, "' final: ", rep.sample_count, " scored, ", r.duplicates, " duplicate(s), ",
              r.rejected, " rejected, ", r.unannounced, " from unannounced workers");
    if (c_.examples > 0 && !items.empty()) print_examples(items, c_.examples);
    if (c_.print_table) print_table(rep, r, scores);
  }

  const MetricsConfig& c_;
  component::Node node_;
  dds::Topic<msg::FetchQuery> query_topic_;
  dds::Topic<msg::Instruction> instruction_topic_;
  dds::Topic<msg::RunControl> control_topic_;
  dds::Topic<msg::ComponentStatus> status_topic_;
  dds::Topic<msg::MetricReport> report_topic_;
  dds::Reader<msg::FetchQuery> queries_;
  dds::Reader<msg::Instruction> instructions_;
  dds::Reader<msg::RunControl> control_;
  dds::Reader<msg::ComponentStatus> statuses_;
  dds::Writer<msg::MetricReport> reports_;
  dds::WaitSet waitset_;
  MetricsCore core_;
  ResultFiles files_;
  MetricsSummary summary_;
  util::RateLimiter log_limit_;
  std::map<std::string, Clock::time_point> last_activity_, next_report_;
};

}  // namespace

void check_startup(const MetricsConfig& c) {
  if (c.options.score.compute_meteor) {
    const std::string& dir = c.options.score.meteor.wordnet_dir;
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec))
      throw std::runtime_error("--wordnet " + dir +
                               ": no such folder (METEOR's WordNet 3.0; or --no-meteor)");
    try {
      metrics::WordNet::shared(dir);
    } catch (const std::exception& e) {
      throw std::runtime_error("--wordnet " + dir + ": " + e.what());
    }
  }
  if (!c.out_dir.empty()) {
    const auto& out = c.out_dir;
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec || !std::filesystem::is_directory(out))
      throw std::runtime_error("--out " + out.string() + ": cannot create the folder" +
                               (ec ? ": " + ec.message() : std::string()));
    // Writable: a probe file made and removed, as the results will be.
    const auto probe = out / (".aben-metrics-probe-" + std::to_string(::getpid()));
    try {
      util::write_file_atomically(probe, "");
    } catch (const std::exception& e) {
      throw std::runtime_error("--out " + out.string() + ": not writable: " + e.what());
    }
    std::filesystem::remove(probe, ec);
  }
}

MetricsSummary run_metrics(const MetricsConfig& c) {
  check_startup(c);
  MetricsLoop loop(c);
  return loop.run();
}

}  // namespace aben::metrics_component
